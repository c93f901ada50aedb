"""Analysis of pagoda HDF5 result files (docs/hdf5-schema.md): loading,
position-sweep and configuration-comparison figures, and a text summary.

Run `python3 -m pagoda_analysis --help` for the command line.
"""

from .load import SUPPORTED_SCHEMA_VERSIONS, Observable, PagodaFileError, PagodaResults, load

__all__ = ["SUPPORTED_SCHEMA_VERSIONS", "Observable", "PagodaFileError", "PagodaResults", "load"]
