from enum import StrEnum


class JobSpecKind(StrEnum):
    CORRELATION = "correlation"
    METAMODEL = "metamodel"
    OPTIMIZE = "optimize"
    SENSITIVITY = "sensitivity"

    def __str__(self) -> str:
        return str(self.value)
