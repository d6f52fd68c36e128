"""The experiment harness: configs, single training runs, resumable sweeps and their reports.

`perlin-rl train / sweep / report / demo` are thin commands over the modules of this package.
It needs the `experiments` extra: `pip install "perlin-rl[experiments]"`.
"""

from perlin_rl.extras import require_extra
from perlin_rl.silencers import import_gym_quietly

# Checked here, before any module of the harness imports them, for every part at once.
require_extra("perlin_rl.experiments", "experiments")
import_gym_quietly()
