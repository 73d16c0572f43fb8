"""The ``tireopt`` command line (typer). Entry point: :data:`cli.main.app`."""
