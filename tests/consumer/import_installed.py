"""Imports the installed Python package (PYTHONPATH names only the install prefix) and runs a
LinCov through it: the package is complete where `cmake --install` put it."""
import sys

import lincov_mc

results = lincov_mc.lincov(lincov_mc.load(sys.argv[1]))
print("python ok", results.key_times[-1], results.sigma("report_D_true", -1, "rel.r"),
      lincov_mc.__file__)
