from enum import StrEnum


class JobSpecKind(StrEnum):
    CORRELATION = "correlation"
    OPTIMIZE = "optimize"
    SENSITIVITY = "sensitivity"

    def __str__(self) -> str:
        return str(self.value)
