/* HDF5 attribute readers against what other tools write (issue 15): h5py and
 * pandas write variable-length UTF-8 strings, numpy bytes and h5dump/h5import
 * fixed-length null-padded ones, Fortran space-padded ones, and many tools
 * one-element arrays where dustrim writes scalars.  The file is made here with
 * HDF5's own API, byte for byte as those tools lay it out, and every text and
 * number must read back as its value; wrong kinds and shapes fail in one line. */
#include <hdf5.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "h5io.h"

/* Write one string attribute on the root: size 0 = variable length. */
static int put_str(hid_t file, const char *name, const char *text, size_t size, H5T_cset_t cset,
                   H5T_str_t pad, hsize_t nelem)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, size ? size : H5T_VARIABLE);
    H5Tset_cset(t, cset);
    H5Tset_strpad(t, pad);
    hid_t s = nelem ? H5Screate_simple(1, &nelem, NULL) : H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(file, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    herr_t r;
    size_t n = nelem ? nelem : 1;
    if (size == 0) {
        const char *v[2] = {text, text};
        r = H5Awrite(a, t, v);
    } else {
        char *buf = calloc(n, size);
        for (size_t i = 0; i < n; i++) {
            memset(buf + i * size, pad == H5T_STR_SPACEPAD ? ' ' : '\0', size);
            size_t l = strlen(text);
            memcpy(buf + i * size, text, l < size ? l : size);
        }
        r = H5Awrite(a, t, buf);
        free(buf);
    }
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
    return r < 0;
}

static int put_num(hid_t file, const char *name, hid_t type, const void *v, hsize_t nelem)
{
    hid_t s = nelem ? H5Screate_simple(1, &nelem, NULL) : H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(file, name, type, s, H5P_DEFAULT, H5P_DEFAULT);
    herr_t r = H5Awrite(a, type, v);
    H5Aclose(a);
    H5Sclose(s);
    return r < 0;
}

int main(void)
{
    char dir[] = "/tmp/dustrim-test-h5s-XXXXXX";
    if (!mkdtemp(dir)) return 1;
    char path[256];
    snprintf(path, sizeof path, "%s/foreign.h5", dir);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const char *utf8 = "\xc2\xb5m \xe2\x80\x94 gr\xc3\xa4in"; /* "µm — gräin" */
    int bad = put_str(file, "schema", "dustrim-piles", 0, H5T_CSET_UTF8, H5T_STR_NULLTERM, 0) ||
              put_str(file, "vlen_ascii", "m", 0, H5T_CSET_ASCII, H5T_STR_NULLTERM, 0) ||
              put_str(file, "vlen_utf8", utf8, 0, H5T_CSET_UTF8, H5T_STR_NULLTERM, 0) ||
              put_str(file, "fixed_nullterm", "kg", 3, H5T_CSET_ASCII, H5T_STR_NULLTERM, 0) ||
              put_str(file, "fixed_nullpad", "m/s", 8, H5T_CSET_ASCII, H5T_STR_NULLPAD, 0) ||
              put_str(file, "fixed_full", "rad", 3, H5T_CSET_ASCII, H5T_STR_NULLPAD, 0) ||
              put_str(file, "fixed_utf8", utf8, 32, H5T_CSET_UTF8, H5T_STR_NULLPAD, 0) ||
              put_str(file, "fixed_spacepad", "J", 6, H5T_CSET_ASCII, H5T_STR_SPACEPAD, 0) ||
              put_str(file, "array1_vlen", "kg/m^3", 0, H5T_CSET_UTF8, H5T_STR_NULLTERM, 1) ||
              put_str(file, "array1_fixed", "s", 4, H5T_CSET_ASCII, H5T_STR_NULLPAD, 1) ||
              put_str(file, "array2_vlen", "m", 0, H5T_CSET_UTF8, H5T_STR_NULLTERM, 2) ||
              put_str(file, "empty_vlen", "", 0, H5T_CSET_UTF8, H5T_STR_NULLTERM, 0) ||
              put_str(file, "long_vlen", "0123456789abcdef", 0, H5T_CSET_UTF8, H5T_STR_NULLTERM,
                      0);
    int32_t i32 = 1;
    int64_t i64 = 7;
    float f32 = 0.25f;
    double whole = 3.0, half = 3.5, two[2] = {1, 2};
    bad = bad || put_num(file, "schema_version", H5T_STD_I32LE, &i32, 0) ||
          put_num(file, "i64_array1", H5T_STD_I64LE, &i64, 1) ||
          put_num(file, "f32", H5T_IEEE_F32LE, &f32, 0) ||
          put_num(file, "f64_whole", H5T_IEEE_F64LE, &whole, 0) ||
          put_num(file, "f64_half", H5T_IEEE_F64LE, &half, 0) ||
          put_num(file, "f64_two", H5T_IEEE_F64LE, two, 2);
    H5Fclose(file);
    CHECK(!bad, "foreign attributes written with HDF5's own API");

    err_t e = {0};
    h5io_file f;
    CHECK(h5io_open(&f, path, "dustrim-piles", 1, &e) == ERR_OK,
          "open: vlen UTF-8 schema name and int32 schema_version accepted (%s)", e.msg);
    char buf[64];
    struct {
        const char *name, *want;
    } ok[] = {
        {"vlen_ascii", "m"},       {"vlen_utf8", utf8},       {"fixed_nullterm", "kg"},
        {"fixed_nullpad", "m/s"},  {"fixed_full", "rad"},     {"fixed_utf8", utf8},
        {"fixed_spacepad", "J"},   {"array1_vlen", "kg/m^3"}, {"array1_fixed", "s"},
        {"empty_vlen", ""},
    };
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        memset(buf, 'x', sizeof buf);
        e = (err_t){0};
        int st = h5io_get_attr_str(&f, "/", ok[i].name, buf, sizeof buf, &e);
        CHECK(st == ERR_OK && !strcmp(buf, ok[i].want), "%s reads '%s' (got '%s', %s)",
              ok[i].name, ok[i].want, st ? "-" : buf, e.msg);
    }
    e = (err_t){0};
    CHECK(h5io_get_attr_str(&f, "/", "array2_vlen", buf, sizeof buf, &e) == ERR_INPUT &&
              strstr(e.msg, "holds 2 values"),
          "a two-element string array is refused: %s", e.msg);
    e = (err_t){0};
    CHECK(h5io_get_attr_str(&f, "/", "long_vlen", buf, 8, &e) == ERR_INPUT &&
              strstr(e.msg, "longer than 7 bytes"),
          "a variable-length string longer than the buffer is refused: %s", e.msg);
    e = (err_t){0};
    CHECK(h5io_get_attr_str(&f, "/", "f32", buf, sizeof buf, &e) == ERR_INPUT &&
              strstr(e.msg, "not a string"),
          "a number where text is expected: %s", e.msg);
    e = (err_t){0};
    CHECK(h5io_get_attr_str(&f, "/", "nothing", buf, sizeof buf, &e) == ERR_INPUT &&
              strstr(e.msg, "missing text attribute 'nothing'"),
          "missing text attribute: %s", e.msg);

    double d = 0;
    int64_t k = 0;
    e = (err_t){0};
    CHECK(h5io_get_attr_f64(&f, "/", "f32", &d, &e) == ERR_OK && d == 0.25,
          "float32 read as a real: %g", d);
    CHECK(h5io_get_attr_f64(&f, "/", "schema_version", &d, &e) == ERR_OK && d == 1,
          "int32 read as a real: %g", d);
    CHECK(h5io_get_attr_i64(&f, "/", "i64_array1", &k, &e) == ERR_OK && k == 7,
          "one-element int64 array read as an integer: %lld", (long long)k);
    CHECK(h5io_get_attr_i64(&f, "/", "f64_whole", &k, &e) == ERR_OK && k == 3,
          "a whole real read as an integer: %lld", (long long)k);
    e = (err_t){0};
    CHECK(h5io_get_attr_i64(&f, "/", "f64_half", &k, &e) == ERR_INPUT &&
              strstr(e.msg, "'f64_half' is not an integer"),
          "3.5 where an integer is expected: %s", e.msg);
    e = (err_t){0};
    CHECK(h5io_get_attr_f64(&f, "/", "f64_two", &d, &e) == ERR_INPUT &&
              strstr(e.msg, "holds 2 values"),
          "a two-element numeric array is refused (no overrun): %s", e.msg);
    e = (err_t){0};
    CHECK(h5io_get_attr_f64(&f, "/", "vlen_ascii", &d, &e) == ERR_INPUT &&
              strstr(e.msg, "not a number"),
          "text where a number is expected: %s", e.msg);
    e = (err_t){0};
    CHECK(h5io_get_attr_i64(&f, "/", "nothing", &k, &e) == ERR_INPUT &&
              strstr(e.msg, "missing integer attribute 'nothing'"),
          "missing integer attribute: %s", e.msg);
    h5io_close(&f);
    unlink(path);
    rmdir(dir);
    CHECK_DONE();
}
