/* Attributes of pagoda's HDF5 files: variable-length UTF-8 strings (h5py returns str) and
 * numeric scalars. Every call reports failure through err. */
#ifndef PG_H5ATTR_H
#define PG_H5ATTR_H

#include <hdf5.h>

#include "core/error.h"

int pg_h5_attr_string(hid_t loc, const char *name, const char *value, pg_error *err);
int pg_h5_attr_long(hid_t loc, const char *name, long long value, pg_error *err);
int pg_h5_attr_double(hid_t loc, const char *name, double value, pg_error *err);

#endif
