/* Replays a fuzz corpus without libFuzzer (make check): calls the harness
 * on every file named on the command line and prints one TAP line each. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int main(int argc, char **argv)
{
    int n = 0;
    for (int i = 1; i < argc; i++) {
        FILE *f = fopen(argv[i], "rb");
        if (!f) {
            printf("not ok %d - %s: cannot read\n", ++n, argv[i]);
            return 1;
        }
        fseek(f, 0, SEEK_END);
        long size = ftell(f);
        fseek(f, 0, SEEK_SET);
        uint8_t *buf = malloc(size > 0 ? (size_t)size : 1);
        size_t got = buf ? fread(buf, 1, (size_t)size, f) : 0;
        fclose(f);
        if (!buf || got != (size_t)size) {
            free(buf);
            printf("not ok %d - %s: short read\n", ++n, argv[i]);
            return 1;
        }
        LLVMFuzzerTestOneInput(buf, got); /* aborts on a failure */
        free(buf);
        printf("ok %d - %s\n", ++n, argv[i]);
    }
    return 0;
}
