# Issue 14, after maze_v1_static_no_contacts.yaml: MuJoCo's contacts make MazeStatic v1 learnable
# for SB3's HalfBeta (4/4 seeds with them, 0/4 without). How? Candidate: the observed velocities,
# which the walls' contacts kick (and the floor damps), so that they tell the policy it touches a
# wall; without contacts they stay the reset's noise. Here the contacts stay on and the
# velocities are zeros in the observation, seeds 0-3 as before (paired by seed): if HalfBeta
# falls to the contact-free rate, the policy learnt from sensing the walls; if it stays, the
# contacts' push on the Point itself is what helps.
#   perlin-rl sweep --config experiments/maze_v1_static_no_velocity.yaml \
#       --out results/maze_v1_static_no_velocity
envs: [mazes/MazeStatic-v1]
env_kwargs: {observe_velocity: false}
seeds: 4
timesteps: 1000000
eval_every: 100000
eval_episodes: 5
samples: per_env
noises: [halfbeta]
