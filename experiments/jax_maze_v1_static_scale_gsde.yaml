# Issue 14's maze runs at scale, the gSDE arm: PPO (the base preset, appendix C table 1, gSDE's
# column: 20 epochs, batch 2048, sde_sample_freq 4) on the custom v1 maze MazeStatic with the jax
# engine's Point (perlin_rl.jax.envs.point_maze: MuJoCo's contacts left out, docs/jax.md) and
# the jax engine's gSDE (perlin_rl.jax.ppo.gsde, every seed vmapped, 50 lanes per call); 50 seeds
# x 1M steps under the "per_env" reading of appendix C's n_steps. The other noises are in
# jax_maze_v1_static_scale.yaml (a store of its own, so that one keeps resuming).
#   perlin-rl sweep --config experiments/jax_maze_v1_static_scale_gsde.yaml --backend jax \
#       --out results/jax_maze_v1_static_scale_gsde
# The contact-free physics is explicit since one id means one physics in every engine (issue 24):
# these runs trained on the jax engine's Point without MuJoCo's contacts.
env_kwargs: {contacts: false}
envs: [mazes/MazeStatic-v1]
seeds: 50
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises: [gsde]
