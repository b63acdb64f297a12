"""``python -m parkmind`` runs the command line (same as the ``parkmind`` entry point)."""

from parkmind.cli.main import app

if __name__ == "__main__":
    app(prog_name="parkmind")
