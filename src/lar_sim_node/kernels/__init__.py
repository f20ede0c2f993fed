"""Compiled (numba) twins of the ``model`` equations: the tether/platform/leash step loop and the
aerostat rigid-body kernel, the named records they take, the workspace builder and the
source-hash keyed numba cache. Tested against ``model``."""
