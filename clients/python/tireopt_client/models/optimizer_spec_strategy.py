from enum import StrEnum


class OptimizerSpecStrategy(StrEnum):
    CMAES = "cmaes"
    DE = "de"
    GA = "ga"
    LSQ = "lsq"

    def __str__(self) -> str:
        return str(self.value)
