"""Input checks shared by the report scripts (plot_*.py, *_table.py, compare_with_paper.py).

A missing, unfinished or foreign results directory gets one line that names it and exit 2,
never a Python traceback.
"""
import csv
import json
import os
import sys


def fail(message):
    print(f"{os.path.basename(sys.argv[0])}: error: {message}", file=sys.stderr)
    sys.exit(2)


def usage(doc):
    print(doc.strip(), file=sys.stderr)
    sys.exit(2)


def results_dir(path, files, made_by):
    """Returns `path` if it is a directory holding every one of `files`, as `made_by` writes."""
    if not os.path.isdir(path):
        fail(f"{path}: no such directory")
    for name in files:
        if not os.path.isfile(os.path.join(path, name)):
            fail(f"{path}: no {name}: not a finished {made_by} output directory")
    return path


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: cannot read it as JSON: {e}")


def guarded(main, *args):
    """Runs main(*args); results whose content is not what the script reads end in one message."""
    try:
        return main(*args)
    except BrokenPipeError:  # the reader went away (… | head): not the results' fault
        os._exit(1)
    except (KeyError, IndexError, ValueError, TypeError, AttributeError, UnicodeDecodeError,
            OverflowError, OSError, csv.Error) as e:
        fail(f"the results do not hold what this script reads ({type(e).__name__}: {e}); "
             "are they the output of the rpbc command the script's usage names?")
