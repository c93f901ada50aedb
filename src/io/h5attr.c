#include "io/h5attr.h"

/* Variable-length UTF-8, so that h5py hands back str. Every rank writes the same value. */
int pg_h5_attr_string(hid_t loc, const char *name, const char *value, pg_error *err)
{
    hid_t type = H5Tcopy(H5T_C_S1);
    if (type < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: H5Tcopy failed");
    herr_t t = H5Tset_size(type, H5T_VARIABLE);
    if (t >= 0)
        t = H5Tset_cset(type, H5T_CSET_UTF8);
    hid_t space = t < 0 ? -1 : H5Screate(H5S_SCALAR);
    hid_t attr = space < 0 ? -1 : H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    herr_t w = attr < 0 ? -1 : H5Awrite(attr, type, &value);
    if (attr >= 0)
        H5Aclose(attr);
    if (space >= 0)
        H5Sclose(space);
    H5Tclose(type);
    if (w < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: cannot write attribute %s", name);
    return PG_OK;
}

/* A scalar attribute of a numeric type (file type ftype, memory type mtype). */
static int attr_scalar(hid_t loc, const char *name, hid_t ftype, hid_t mtype, const void *value,
                       pg_error *err)
{
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attr = space < 0 ? -1 : H5Acreate2(loc, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT);
    herr_t w = attr < 0 ? -1 : H5Awrite(attr, mtype, value);
    if (attr >= 0)
        H5Aclose(attr);
    if (space >= 0)
        H5Sclose(space);
    if (w < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: cannot write attribute %s", name);
    return PG_OK;
}

int pg_h5_attr_long(hid_t loc, const char *name, long long value, pg_error *err)
{
    return attr_scalar(loc, name, H5T_NATIVE_LLONG, H5T_NATIVE_LLONG, &value, err);
}

int pg_h5_attr_double(hid_t loc, const char *name, double value, pg_error *err)
{
    return attr_scalar(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, err);
}

