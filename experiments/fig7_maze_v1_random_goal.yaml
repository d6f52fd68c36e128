# Issue 25 run 1, figure 7 on the real MazeRandomGoal-v1: the jax engine on MuJoCo's own physics with
# its contacts (the gymnasium env's step bit for bit, perlin_rl.envs.mujoco_maze.batch), PPO
# with the base preset under the "per_env" reading of appendix C's n_steps, the seven arms of
# the committed maze sweeps (Perlin at k_speed 0.33, 0.1 and 0.05, white, pink, HalfBeta, gSDE
# in a program of its own), 24 seeds x 1M steps, their evaluations (5 deterministic and 5
# noisy episodes every 100k steps). 24 seeds cost what 20 do: the engine trains 8 seeds of the
# six noise arms per call (48 lanes), and a last call of 4 seeds would be padded to 48.
# Pre-registered criterion and tests: docs/results.md, "Figure 7 on the real mazes".
#   perlin-rl sweep --config experiments/fig7_maze_v1_random_goal.yaml --backend jax \
#       --out results/fig7_maze_v1_random_goal
envs: [mazes/MazeRandomGoal-v1]
seeds: 24
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises:
  - perlin
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
  - {name: perlin-k0.05, kind: perlin, noise_kwargs: {k_speed: 0.05}}
  - white
  - pink
  - halfbeta
  - gsde
