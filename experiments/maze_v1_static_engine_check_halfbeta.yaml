# Issue 14's engine check on the maze, two more HalfBeta seeds on the SB3 engine: SB3's
# HalfBeta reached the goal in all 5 evaluation episodes in each of its first 3 seeds of
# maze_v1_static_engine_check.yaml, where the jax engine's final policy does so in about a
# quarter of its seeds. Same task, budget, reading and schedule; seeds 4 and 5.
#   perlin-rl sweep --config experiments/maze_v1_static_engine_check_halfbeta.yaml \
#       --out results/maze_v1_static_engine_check_halfbeta
envs: [mazes/MazeStatic-v1]
seeds: [4, 5]
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises: [halfbeta]
