# Issue 14's engine check on the maze, white noise on the SB3 engine: is the jax engine's
# lower goal reaching on MazeStatic v1 (HalfBeta 10 of 50 seeds with all 5 final episodes at
# the goal, against 6 of 6 on SB3) particular to HalfBeta? White reaches the goal in 7 of 50
# jax seeds. Same task, budget, reading and schedule as maze_v1_static_engine_check.yaml.
#   perlin-rl sweep --config experiments/maze_v1_static_engine_check_white.yaml \
#       --out results/maze_v1_static_engine_check_white
envs: [mazes/MazeStatic-v1]
seeds: 2
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises: [white]
