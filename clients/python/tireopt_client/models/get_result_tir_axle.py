from enum import StrEnum


class GetResultTirAxle(StrEnum):
    BOTH = "both"
    FRONT = "front"
    REAR = "rear"

    def __str__(self) -> str:
        return str(self.value)
