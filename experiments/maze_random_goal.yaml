# Issue 6, the custom MazeRandomGoal (paper fig. 7): PPO with the base preset, all five noises,
# 5 seeds, 300k steps per run (a reduced budget; see docs/results.md).
#   perlin-rl sweep --config experiments/maze_random_goal.yaml --out runs/maze_random_goal
envs: [mazes/MazeRandomGoal-v0]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 5
timesteps: 300000
eval_every: 25000
eval_episodes: 5
