"""ISO-like open-loop test maneuvers: catalogue, programs and the batched runner."""
