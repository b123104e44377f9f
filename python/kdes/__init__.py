"""kdes: depth kernel descriptors and covariance descriptors for RGB-D object recognition.

See docs/python.md. NumPy arrays returned by kdes are read-only views of kdes's memory
(no copy; np.array(a) copies); long calls release the GIL.
"""
from ._kdes import *  # noqa: F401,F403
from ._kdes import __version__  # noqa: F401
