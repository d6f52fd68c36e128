# Issue 14's engine check on the maze: the SB3 engine (MuJoCo's Point of the MujocoMaze port) on
# the same task, budget, reading and evaluation schedule as jax_maze_v1_static_scale.yaml, for
# the arm that reaches the goal most often there (HalfBeta) and Perlin's default k_speed (0.33,
# which never reached it there), 4 seeds each: do the two engines give the same learning curves
# and goal-reaching within what 4 seeds can tell?
#   perlin-rl sweep --config experiments/maze_v1_static_engine_check.yaml \
#       --out results/maze_v1_static_engine_check
envs: [mazes/MazeStatic-v1]
seeds: 4
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises: [halfbeta, perlin]
