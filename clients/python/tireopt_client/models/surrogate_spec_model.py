from enum import StrEnum


class SurrogateSpecModel(StrEnum):
    GP = "gp"
    MLP = "mlp"

    def __str__(self) -> str:
        return str(self.value)
