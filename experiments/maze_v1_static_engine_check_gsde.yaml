# Issue 14, after jax_maze_v1_static_scale_gsde.yaml (the jax engine's gSDE reaches the goal of
# the contact-free maze in 30 of 50 seeds, more than any other arm): the same arm on the MuJoCo
# maze, so that the engines table has every noise. SB3's gSDE (table 1's gSDE column), 3 seeds,
# same task, budget, reading and schedule as maze_v1_static_engine_check.yaml.
#   perlin-rl sweep --config experiments/maze_v1_static_engine_check_gsde.yaml \
#       --out results/maze_v1_static_engine_check_gsde
envs: [mazes/MazeStatic-v1]
seeds: 3
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises: [gsde]
