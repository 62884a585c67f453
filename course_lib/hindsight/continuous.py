"""Old name of :mod:`course_lib.hindsight.pchid_reach` (PCHID on PointReach), kept for chapter 11's import."""
from .pchid_reach import *  # noqa: F401,F403
from .pchid_reach import __all__  # noqa: F401
