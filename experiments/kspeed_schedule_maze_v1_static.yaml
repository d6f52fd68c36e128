# Issue 27 section 2, k_speed schedules on the real MazeStatic-v1: the jax engine on MuJoCo's own
# physics with its contacts (perlin_rl.envs.mujoco_maze.batch), PPO with the base preset under
# the "per_env" reading of appendix C's n_steps, 20 seeds x 1M steps (1,064,960 trained: whole
# evaluation periods), the evaluations of fig7_maze_v1_static.yaml (5 deterministic and 5 noisy
# episodes every 100k steps). Arms: Perlin slow to fast (k_speed 0.05 -> 0.33 and 0.1 -> 0.33,
# linear in SB3's progress_remaining, set at each rollout's start), Perlin fixed at 0.1 and at
# the paper's 0.33, HalfBeta, and gSDE (trained in a program of its own).
# Cost estimate from the fig7 plan in docs/results.md (48 lanes of the six noise arms, 2 XLA
# devices, 2 host-physics workers: about 49 min per call of 1M steps): the five noise arms x 20
# seeds are two calls of 50 lanes, about 1 h 45 min; gSDE's 20 lanes (the plan's 24 took about
# 30 min) about 25 min: about 2 h 10 min on both cores (fig7's first call took 117 min instead
# of 49 beside development jobs).
#   perlin-rl sweep --config experiments/kspeed_schedule_maze_v1_static.yaml --backend jax \
#       --out results/kspeed_schedule_maze_v1_static
envs: [mazes/MazeStatic-v1]
seeds: 20
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises:
  - {name: perlin-lin0.05-0.33, kind: perlin, noise_kwargs: {k_speed: lin_0.05_0.33}}
  - {name: perlin-lin0.1-0.33, kind: perlin, noise_kwargs: {k_speed: lin_0.1_0.33}}
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
  - perlin
  - halfbeta
  - gsde
