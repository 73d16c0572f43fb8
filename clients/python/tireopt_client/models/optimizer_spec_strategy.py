from enum import StrEnum


class OptimizerSpecStrategy(StrEnum):
    AUTO = "auto"
    CMAES = "cmaes"
    DE = "de"
    GA = "ga"
    GALSQ = "ga+lsq"
    LSQ = "lsq"
    SOBOL = "sobol"

    def __str__(self) -> str:
        return str(self.value)
