"""``python -m verify``: the command line (:func:`verify.cli.main`) under its supervisor, the hard wall
clock of every command (:mod:`verify.supervisor`)."""

import sys

if __name__ == "__main__":
    from verify.supervisor import program

    sys.exit(program())
