"""Settings of the method's genetic algorithm (the names are the API's too).

Defaults are the method's: 16-bit coding, Sobol-scrambled initial population of 120,
elitist survival among parents and children, 4-point crossover with probability 1,
bit-flip mutation with a rate and a population size that shrink with the error

    p_M(t+1) = (p_M0 − p_Mmin) · (Err(t)/Err0)^β + p_Mmin        (p_M0 = 0.1, p_Mmin = 0, β = 0.5)
    N(t+1)   = (N0 − N_min) · (Err(t)/Err0)^α + N_min             (N0 = 120, N_min = 70, α = 0.5)

(Err(t): best error of generation t, Err0: of generation 0), and three stop criteria —
fitness (best Err < ``target_error`` = 1 %), derivative (best Err improved by less than
``derivative_tol`` = 0.05 over ``derivative_window`` = 4 generations) and time
(``max_generations`` = 100, optionally ``max_wall_s``) — whichever fires first.
"""

from __future__ import annotations

from typing import Literal, Self

from pydantic import Field, model_validator

from ga.stopping import StopSettings


class GASettings(StopSettings):
    """Validated GA settings (and the stop settings of :class:`StopSettings`)."""

    pop0: int = Field(120, ge=2, le=100_000, description="Initial population N0 (Sobol)")
    pop_min: int = Field(70, ge=2, description="Minimum population N_min")
    alpha: float = Field(0.5, ge=0, description="Exponent α of the population schedule")
    bits: int = Field(16, ge=1, le=30, description="Bits per design variable")
    coding: Literal["gray", "binary"] = Field(
        "gray", description="Bit coding of the integer grid (reflected Gray or plain binary)"
    )
    n_crossover_points: int = Field(4, ge=1, description="Cut points of the n-point crossover")
    p_crossover: float = Field(1.0, ge=0, le=1, description="Crossover probability per pair")
    p_mutation0: float = Field(0.1, ge=0, le=1, description="Initial mutation rate p_M0")
    p_mutation_min: float = Field(0.0, ge=0, le=1, description="Minimum mutation rate p_Mmin")
    mutation_unit: Literal["variable", "bit"] = Field(
        "variable",
        description="p_M per design variable (one of its bits flips) or per bit",
    )
    mating: Literal["random", "tournament"] = Field(
        "random", description="Mating selection: uniform random pairs or binary tournaments"
    )
    beta: float = Field(0.5, ge=0, description="Exponent β of the mutation schedule")

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        if self.pop_min > self.pop0:
            raise ValueError(f"pop_min: {self.pop_min} must be <= pop0 ({self.pop0})")
        if self.p_mutation_min > self.p_mutation0:
            raise ValueError(
                f"p_mutation_min: {self.p_mutation_min} must be <= p_mutation0 ({self.p_mutation0})"
            )
        return self
