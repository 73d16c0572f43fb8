"""The ``tireopt`` command line (typer). Entry point: :data:`services.cli.main.app`."""
