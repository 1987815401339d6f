/* h5edit: damage an HDF5 file on purpose, for the bad-input suite
 * (tests/test_bad_input.sh).  Not a dustrim program: it edits in place.
 *
 *   h5edit set FILE DATASET INDEX VALUE   element INDEX (row-major) := VALUE
 *                                         ("nan", "inf", "-1", "1e-3", ...)
 *   h5edit del FILE DATASET               remove the dataset
 *   h5edit cols FILE DATASET K            rewrite a rank-2 dataset keeping
 *                                         its first K columns
 *   h5edit attr FILE OBJECT NAME TEXT     set a text attribute
 *   h5edit num FILE OBJECT NAME VALUE     set a scalar double attribute
 * Exit 0 on success, 1 otherwise. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>
#include <hdf5_hl.h>

static int set_elem(hid_t f, const char *dset, long long idx, double v)
{
    hid_t d = H5Dopen2(f, dset, H5P_DEFAULT);
    if (d < 0) return 1;
    hid_t s = H5Dget_space(d);
    int rank = H5Sget_simple_extent_ndims(s);
    hsize_t dims[8], coord[8];
    H5Sget_simple_extent_dims(s, dims, NULL);
    for (int a = rank - 1; a >= 0; a--) {
        coord[a] = (hsize_t)(idx % (long long)dims[a]);
        idx /= (long long)dims[a];
    }
    H5Sselect_elements(s, H5S_SELECT_SET, 1, coord);
    hsize_t one = 1;
    hid_t m = H5Screate_simple(1, &one, NULL);
    int bad = H5Dwrite(d, H5T_NATIVE_DOUBLE, m, s, H5P_DEFAULT, &v) < 0;
    H5Sclose(m);
    H5Sclose(s);
    H5Dclose(d);
    return bad;
}

static int keep_cols(hid_t f, const char *dset, hsize_t k)
{
    hid_t d = H5Dopen2(f, dset, H5P_DEFAULT);
    if (d < 0) return 1;
    hid_t s = H5Dget_space(d);
    hsize_t dims[2];
    if (H5Sget_simple_extent_ndims(s) != 2) return 1;
    H5Sget_simple_extent_dims(s, dims, NULL);
    double *x = malloc(dims[0] * dims[1] * sizeof *x), *y = malloc(dims[0] * k * sizeof *y);
    if (!x || !y || H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x) < 0) return 1;
    for (hsize_t i = 0; i < dims[0]; i++)
        for (hsize_t c = 0; c < k; c++) y[i * k + c] = x[i * dims[1] + c];
    char units[256] = "";
    H5LTget_attribute_string(f, dset, "units", units);
    H5Sclose(s);
    H5Dclose(d);
    H5Ldelete(f, dset, H5P_DEFAULT);
    hsize_t nd[2] = {dims[0], k};
    if (H5LTmake_dataset_double(f, dset, 2, nd, y) < 0) return 1;
    H5LTset_attribute_string(f, dset, "units", units);
    free(x);
    free(y);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: h5edit set|del|cols|attr|num FILE ARGS...\n");
        return 1;
    }
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(argv[2], H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0) {
        fprintf(stderr, "h5edit: %s: cannot open\n", argv[2]);
        return 1;
    }
    int bad = 1;
    if (!strcmp(argv[1], "set") && argc == 6)
        bad = set_elem(f, argv[3], atoll(argv[4]), strtod(argv[5], NULL));
    else if (!strcmp(argv[1], "del") && argc == 4)
        bad = H5Ldelete(f, argv[3], H5P_DEFAULT) < 0;
    else if (!strcmp(argv[1], "cols") && argc == 5)
        bad = keep_cols(f, argv[3], (hsize_t)atoll(argv[4]));
    else if (!strcmp(argv[1], "attr") && argc == 6)
        bad = H5LTset_attribute_string(f, argv[3], argv[4], argv[5]) < 0;
    else if (!strcmp(argv[1], "num") && argc == 6) {
        double v = strtod(argv[5], NULL);
        bad = H5LTset_attribute_double(f, argv[3], argv[4], &v, 1) < 0;
    }
    bad |= H5Fclose(f) < 0;
    if (bad) fprintf(stderr, "h5edit: %s %s: failed\n", argv[1], argv[2]);
    return bad;
}
