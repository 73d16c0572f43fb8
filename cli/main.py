"""``tireopt`` entry point: sub-command groups and the demo."""

from __future__ import annotations

import typer

from cli import (
    analysis_commands,
    demo,
    metamodel_commands,
    ratings_commands,
    service_commands,
    sim_commands,
    tire_commands,
    validation_commands,
)

app = typer.Typer(
    help="tireopt: virtual tire design (Magic Formula tire core, vehicle maneuvers, GA).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.add_typer(tire_commands.app, name="tire")
app.command("demo")(demo.demo_command)
app.command("simulate")(sim_commands.simulate_command)
app.command("catalog")(sim_commands.catalog_command)
app.command("serve")(service_commands.serve_command)
app.command("coordinator")(service_commands.coordinator_command)
app.command("optimize")(service_commands.optimize_command)
app.command("validate")(validation_commands.validate_command)
app.command("compensate")(validation_commands.compensate_command)
app.command("sensitivity")(analysis_commands.sensitivity_command)
app.command("correlate")(analysis_commands.correlate_command)
app.command("ratings")(ratings_commands.ratings_command)
app.command("worker")(service_commands.worker_command)
app.command("workers")(service_commands.workers_command)
app.add_typer(metamodel_commands.metamodel_app, name="metamodel")
app.add_typer(service_commands.keys_app, name="keys")
app.add_typer(service_commands.db_app, name="db")

if __name__ == "__main__":  # pragma: no cover
    app()
