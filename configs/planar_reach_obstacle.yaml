# Planar reaching around an obstacle (SoMoGym's PlanarReachingObstacle-v0: its
# PlanarReaching with a fixed cylinder of radius 1 cm at (1.5, 6) cm, tangent to
# the rest arm; targets at lateral 2.75-4 cm, along 5-8 cm beyond it, a target
# tip angle, action noise), the defaults embedded in the binary. A file given
# with --config needs only the fields it changes.
task: planar_reach_obstacle

# The soft arm, SI units. Defaults behave like SoMoGym's arm.
arm:
  length_m: 0.1                  # total length, m (SoMoGym: 10 units)
  actuators: 4                   # actuators in series, one bending axis each
  radius_m: 0.005                # cross-section radius, m
  mass_kg: 0.01                  # total mass, kg
  bending_stiffness_n_m2: 5.0e-4 # EI of the continuous arm, N m^2
  damping_time_s: 0.04           # joint damping / joint stiffness, s (settles a step in ~0.3 s)
  max_bend_rad: 2.86             # bend of one free actuator at full torque, rad

physics:
  physics_dt_s: auto             # physics step, s (a divisor of env.action_time_s), or auto: the
                                 # largest faithful step measured per N (fidelity --sweep)
  integrator: auto               # euler | implicit | rk4, or auto (measured per N)
  solver_iterations: 100         # constraint solver iterations per step
  solver_tolerance: 1.0e-8       # constraint solver tolerance
  solver: newton                 # newton | pgs | cg (newton: MuJoCo's default, cheapest under contact)
  jacobian: auto                 # dense | sparse | auto (MuJoCo: dense below 60 dofs)
  spring_midpoint: 0.3           # c: Euler's spring acts at (1-c) q_k + c q_k+1 (hinge damping
                                 # + c dt stiffness; vanishes as dt -> 0); the auto table assumes 0.3
  resting_solver: null           # solver while the arm touches nothing (the block resting alone: PGS
                                 # in a few sweeps, not Newton's nv x nv factorization); null = solver
  resting_island: false          # in_hand_manipulation and block_push only (contacts solved over the bodies they touch)
  fold_damping: true             # fold the hinge damping into the mass matrix the contacts are solved
                                 # with (Euler's implicit damping in the contact law too; mj_step's
                                 # order, false, makes the contacts chatter: 6 mm off at 10/3 ms)

# How the arm collides with the obstacle (its only contact; friction 0.25 as SoMoGym's
# PyBullet product 0.5 x 0.5).
contact:
  skin_spheres: 80               # collision spheres of the arm's radius every L/80 = 1.25 mm of arc,
                                 # the same at every N (0 = the segment capsules collide: contact
                                 # points, and the push's stiffness, grow with N; fidelity --contact)
  timeconst_s: 0.02              # the skin's contact time constant (MuJoCo solref), s
  impedance: [0.9, 0.95]         # the skin's solimp dmin, dmax (impedance at 0 and 1 mm penetration)

env:
  action_time_s: 0.01            # each action is held this long, s
  episode_steps: 100             # action steps per episode
  torque_rate_per_s: 0.4         # torque ramp, fraction of max torque per s (SoMoGym: 0.4)
  settle_time_s: 0.5             # zero-action settling of the rest state, s (once per model)
  gravity_factor: 0.25           # fraction of 9.81 m/s^2, along the arm (SoMoGym: 0.25)
  block_start_noise_m: 0.0       # pushing only; unused here
  action_noise_std: 0.1          # Gaussian noise on each action every step, then clipped to [-1, 1],
                                 # fraction of max torque (SoMoGym: 0.1; none during the settle)

# PPO (CleanRL's ppo_continuous_action names and details).
ppo:
  num_envs: 32                   # parallel environments per rollout
  num_steps: 100                 # rollout length per env between updates (env steps): one whole
                                 # episode, so every batch holds every phase of the ramp
  num_minibatches: 16            # minibatches per epoch (batch 3200 -> 200 each)
  update_epochs: 5               # passes over the rollout per update
  learning_rate: 1.0e-3          # Adam step size at the start
  anneal_lr: true                # decay the step size linearly to 0
  gamma: 0.99                    # discount per env step
  gae_lambda: 0.95               # GAE lambda
  norm_adv: true                 # normalize advantages per minibatch
  clip_coef: 0.2                 # surrogate clipping range
  clip_vloss: true               # clip the value change as well
  ent_coef: 0.0                  # entropy bonus weight
  vf_coef: 0.5                   # value loss weight
  max_grad_norm: 0.5             # global gradient-norm clip
  target_kl: null                # stop an update early above this KL (nats); null = never
  actor_hidden: [64, 64]         # actor hidden widths (tanh)
  critic_hidden: [64, 64]        # critic hidden widths (tanh)
  init_log_std: -1.0             # initial log std of the Gaussian policy
  norm_obs: true                 # running observation normalization (saved with the policy)
  norm_reward: true              # scale rewards by the running return std
  obs_clip: 10.0                 # clip normalized observations to +-this
  reward_clip: 10.0              # clip scaled rewards to +-this
  adam_eps: 1.0e-5               # Adam epsilon

train:
  total_steps: 2500000          # env steps to train (--steps); reaching's budget
  segments: 5                    # segments per actuator at one fidelity (--segments)
  env_threads: 2                 # rollout workers (--threads): each steps its chunk of the envs with its own
                                 # policy copy for the whole rollout; the update runs between rollouts (it
                                 # replaced rollout.mode and ppo.overlap, which are ignored: EXPERIMENTS.md issue 29)
  seed: 0                        # seed (--seed)
  checkpoint_every_updates: 10   # checkpoint cadence (also at the end and on Ctrl-C)
  keep_checkpoints: 3            # checkpoints kept
  plot_every_updates: 10         # plots/training.png refresh cadence
  eval_every_steps: 100000       # top-N evaluation cadence, env steps (0 = never); excluded from wall_s
  eval_episodes: 50              # episodes per evaluation (deterministic actions)
  eval_seed: 777001              # seed of the evaluation episodes: the same in every arm
  eval_segments: null            # top N to evaluate at; null = the last curriculum stage
  until_success: null            # stop when learned (--until): end once until_evals consecutive top-N
                                 # evaluations scored at least this success fraction, 0 < x <= 1; null = off
  until_evals: 3                 # consecutive evaluations at until_success or above that end the run (--until-evals)

# The fidelity curriculum (the thesis's schedule). `train --segments N` turns it off.
curriculum:
  enabled: true                  # train through the stages when --segments is not given
  # Two stages, N=2 then N=5, 40 / 60 % (issue 35). The top N by measurement: `fidelity
  # --task planar_reach_obstacle --segments 20 --across-n` puts the cheapest N within the judge's
  # bounds of N=20 at N=2 (N=5: 0.055 / 0.29 mm), and every policy scores at N=5 as at N=15
  # (fresh seeds 4002, 4005, 200 episodes: 33.0 / 34.0 and 35.5 / 36.0 %). On fresh seeds
  # 4000-4007: 34.5-51.0 % at N=5 (mean 40.6 %) in 83-124 s, constant N=5 34.0-48.0 % (mean
  # 41.0 %) in 88-125 s: no faster to 90 % of constant's final (IQM <= 1.07x), N=2 being only
  # 1.3x cheaper than N=5 here. The old N = 2 / 5 / 15 at 40 / 40 / 20 %: 34.5-44.5 % at N=15
  # (mean 40.9 %) in 244-351 s (seeds 3000-3007). The task's ceiling is 44-45 % (`reachable`).
  stages: [2, 5]                 # segments per actuator of each stage, rising
  rule: fixed                    # fixed | adaptive | gap (transfer gap, needs eval_every_steps)
  stage_fractions: [2, 3]        # fixed rule: share of the step budget per stage (40/60 %)
  success_threshold: 0.6         # adaptive: smoothed training success that ends a stage
  window_updates: 5              # adaptive: updates averaged for success and plateau (16k steps)
  plateau_min_gain: 20.0         # adaptive: smoothed return gain (per window) below which a stage has plateaued
  min_stage_fraction: 0.05       # adaptive/gap: shortest stage, fraction of the budget
  max_stage_fraction: 0.45       # adaptive/gap: longest non-final stage, fraction of the budget
  gap_tolerance: 0.1             # gap: leave when current-N success exceeds top-N success by this
  gap_patience_evals: 3          # gap: evaluations over which the top-N return must improve
  gap_plateau_min_gain: 100.0    # gap: top-N return gain (best of the last evals) below which to leave
  restart_lr: false              # with ppo.anneal_lr: at every switch the step size restarts at
                                 # ppo.learning_rate and anneals to 0 over the rest of the run
  # mix: [{5: 0.75, 20: 0.25}, {20: 1.0}]   # optional, one entry per stage: the share of the
                                 # rollout's envs at each N (a mixed-fidelity batch; the stage's N among them)
