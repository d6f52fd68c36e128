# Issue 14's test of the engine gap on the maze: is it MuJoCo's contacts? SB3's HalfBeta reaches
# the goal in all 5 evaluation episodes in 6 of 6 seeds on MazeStatic v1
# (maze_v1_static_engine_check*.yaml), the jax engine's in 10 of 50; the jax Point is MuJoCo's
# physics with contacts off (tests/jax/test_point_maze.py: whole episodes equal). Here SB3 trains
# on that same contact-free physics, seeds 0-3 as in the engine check (paired by seed): if
# HalfBeta falls to the jax engine's rate, the contacts are the cause; if it stays, the engine's
# PPO is.
#   perlin-rl sweep --config experiments/maze_v1_static_no_contacts.yaml \
#       --out results/maze_v1_static_no_contacts
envs: [mazes/MazeStatic-v1]
env_kwargs: {contacts: false}
seeds: 4
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises: [halfbeta]
