"""``python -m rovctl.cli``: the command line, :func:`rovctl.cli.run`."""

from . import run

if __name__ == "__main__":  # run by ``python -m rovctl.cli``, not on import
    run()
