# Shared settings of the scripts: OpenMPI refuses root without these, and Debian's
# python3 (which sees python3-h5py & co.) is used even when another python3 is first on PATH.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
PAGODA_PYTHON=/usr/bin/python3
[ -x "$PAGODA_PYTHON" ] || PAGODA_PYTHON=python3
