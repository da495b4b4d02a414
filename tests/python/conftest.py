"""Finds the module and the CLI of the build tree: VISGRAD_BUILD (set by ctest), else ./build."""
import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("VISGRAD_BUILD", os.path.join(ROOT, "build"))
sys.path.insert(0, BUILD)
