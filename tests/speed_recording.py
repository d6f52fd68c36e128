"""A callback for the k_speed schedule tests of both drop-ins (sb3 and sbx share SB3's learn)."""

from stable_baselines3.common.callbacks import BaseCallback


class SpeedAtRolloutStart(BaseCallback):
    """Records the training process's k_speed at each rollout's start (after the progress)."""

    def __init__(self, process_of) -> None:
        super().__init__()
        self.process_of = process_of
        self.speeds: list[float] = []

    def _on_rollout_start(self) -> None:
        self.speeds.append(self.process_of(self.model).k_speed)

    def _on_step(self) -> bool:
        return True
