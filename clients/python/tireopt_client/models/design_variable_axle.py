from enum import StrEnum


class DesignVariableAxle(StrEnum):
    BOTH = "both"
    FRONT = "front"
    REAR = "rear"

    def __str__(self) -> str:
        return str(self.value)
