# Issue 14, after maze_v1_static_no_contacts.yaml showed that the jax maze is the v1 maze without
# MuJoCo's contacts (a harder task): the MuJoCo maze's own rates come from SB3 only. There it
# has HalfBeta (6 seeds), Perlin at k_speed 0.33 (4) and white (2); here the two arms that
# matter next for figure 7: Perlin at k_speed 0.1 (the jax maze's best Perlin) and pink, 3 seeds
# each, same task, budget, reading and schedule as maze_v1_static_engine_check.yaml.
#   perlin-rl sweep --config experiments/maze_v1_static_engine_check_perlin_pink.yaml \
#       --out results/maze_v1_static_engine_check_perlin_pink
envs: [mazes/MazeStatic-v1]
seeds: 3
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises:
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
  - pink
