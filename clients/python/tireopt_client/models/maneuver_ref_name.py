from enum import StrEnum


class ManeuverRefName(StrEnum):
    BRAKING_IN_TURN = "braking_in_turn"
    FREQUENCY_RESPONSE = "frequency_response"
    RAMP_STEER = "ramp_steer"
    SINGLE_SINE = "single_sine"
    STEP_STEER = "step_steer"
    STRAIGHT_BRAKING = "straight_braking"
    STRAIGHT_RUNNING = "straight_running"
    WEAVE = "weave"

    def __str__(self) -> str:
        return str(self.value)
