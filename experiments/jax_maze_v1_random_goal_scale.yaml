# Issue 14's maze runs at scale: PPO (base preset) on the custom v1 maze MazeRandomGoal with the jax
# engine's Point (perlin_rl.jax.envs.point_maze: MuJoCo's contacts left out, docs/jax.md), the
# noises that have a JAX version plus Perlin at k_speed 0.05 and 0.1; 50 seeds x 1M steps.
#   perlin-rl sweep --config experiments/jax_maze_v1_random_goal_scale.yaml --backend jax \
#       --out results/jax_maze_v1_random_goal_scale
# Reading of appendix C's n_steps: per_env, the one under which white noise fails on
# MountainCar as figure 6a shows (issue 11 run 1, docs/results.md); total is not run here.
# The contact-free physics is explicit since one id means one physics in every engine (issue 24):
# these runs trained on the jax engine's Point without MuJoCo's contacts.
env_kwargs: {contacts: false}
envs: [mazes/MazeRandomGoal-v1]
seeds: 50
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises:
  - perlin
  - white
  - pink
  - halfbeta
  - {name: perlin-k0.05, kind: perlin, noise_kwargs: {k_speed: 0.05}}
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
