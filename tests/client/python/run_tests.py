#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs the Python binding tests: run_tests.py [test_module ...] (default: every test_*.py
here). The binding is imported from capi/bindings/python of this repository; the library
comes from $CINETRACK_LIBRARY (ctest sets it) or the binding's own search. Exit status 0
only when every test passed."""
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, os.pardir, os.pardir, os.pardir))
sys.path[:0] = [os.path.join(ROOT, "capi", "bindings", "python"), HERE]


def main(argv):
    loader = unittest.TestLoader()
    if argv:
        suite = unittest.TestSuite(loader.loadTestsFromName(name[:-3] if name.endswith(".py") else name)
                                   for name in argv)
    else:
        suite = loader.discover(HERE, pattern="test_*.py", top_level_dir=HERE)
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    if result.testsRun == 0:
        print("no tests ran", file=sys.stderr)
        return 1
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
