"""A script of scripts/ loaded as a module for its tests (its file name may have dashes)."""

import importlib.util
import os

SOURCE_DIR = os.environ.get("HULLCAP_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def load(module_name, file_name):
    spec = importlib.util.spec_from_file_location(module_name, os.path.join(SOURCE_DIR, "scripts", file_name))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
