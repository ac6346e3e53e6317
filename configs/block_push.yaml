# Planar block pushing (SoMoGym's PlanarBlockPushEnv), the defaults embedded
# in the binary. A file given with --config needs only the fields it changes.
task: block_push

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
  resting_solver: null           # the solver of resting-only steps when resting_island is false (pgs:
                                 # the block alone in a few sweeps, not Newton's nv x nv factorization)
  resting_island: true           # while the arm touches nothing, the block's resting contacts solved over
                                 # its own 6 dofs and the arm's acceleration without its mass matrix
                                 # (the same problem to solver_tolerance: experiments/speed/planar_env.sh)
  fold_damping: true             # fold the hinge damping into the mass matrix the contacts are solved
                                 # with (Euler's implicit damping in the contact law too): the push then
                                 # converges in N (false: mj_step's order, which does not; EXPERIMENTS.md)

# How the arm collides (pushing's block; reaching has collisions off).
contact:
  skin_spheres: 80               # collision spheres of the arm's radius every L/80 = 1.25 mm of arc,
                                 # the same at every N (0 = the segment capsules collide: contact
                                 # points, and the push's stiffness, grow with N; fidelity --contact)
  timeconst_s: 0.02              # the skin's contact time constant (MuJoCo solref), s
  impedance: [0.95, 0.99]        # the skin's solimp dmin, dmax (impedance at 0 and 1 mm penetration;
                                 # the arm sinks ~1.2 mm into the block, [0.9, 0.95]: ~2.5 mm)

env:
  action_time_s: 0.01            # each action is held this long, s
  episode_steps: 100             # action steps per episode
  torque_rate_per_s: 0.8         # torque ramp, fraction of max torque per s (SoMoGym: 0.8)
  settle_time_s: 0.5             # zero-action settling of the rest state, s (once per model)
  gravity_factor: 1.0            # fraction of 9.81 m/s^2 (holds the block on the floor)
  block_start_noise_m: 0.003     # uniform +-3 mm on each coordinate of the block's start, m
  action_noise_std: 0.0          # Gaussian noise on each action, fraction of max torque (0 = none)

# PPO (CleanRL's ppo_continuous_action names and details).
ppo:
  num_envs: 16                   # parallel environments per rollout
  num_steps: 128                 # rollout length per env between updates (env steps)
  num_minibatches: 4             # minibatches per epoch (batch 2048 -> 512 each)
  update_epochs: 10              # passes over the rollout per update
  learning_rate: 3.0e-4          # Adam step size at the start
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
  init_log_std: 0.0              # initial log std of the Gaussian policy
  noise_hold_steps: 10           # env steps each exploration draw is held (or until the episode ends): under
                                 # the 0.8/s ramp fresh draws random-walk the applied torque by ~8 % of full
                                 # torque in an episode, draws held 0.1 s by ~25 %; the push is found after
                                 # 18-70k steps instead of 54-168k (issue 36, tuning seeds 1-11)
  norm_obs: true                 # running observation normalization (saved with the policy)
  norm_reward: true              # scale rewards by the running return std
  obs_clip: 10.0                 # clip normalized observations to +-this
  reward_clip: 10.0              # clip scaled rewards to +-this
  adam_eps: 1.0e-5               # Adam epsilon

train:
  total_steps: 300000           # env steps to train (--steps): 250k at N=5, 50k at N=10 (issue 36: with the
                                 # held exploration draw every one of tuning seeds 1-11 held >= 97 % at N=10 and
                                 # >= 91.5 % at N=20; EXPERIMENTS.md "The main job in 30 seconds")
  segments: 10                   # segments per actuator at one fidelity (--segments, or the curriculum off)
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

# The fidelity curriculum: 5/6 of the steps at N=5, the last 1/6 at N=10 (issue 36; 75 / 25 %
# from issue 21 on). N = 5 then 10 was chosen on tuning seed 0 (with the contact skin a constant
# N=5 policy scores 92 % at N=10, constant N=10's 83 %) and judged on fresh seeds 100-104 against
# constant N=10 (2M steps): 90 % of constant's final success in 0.45x its wall time (IQM 0.34x).
# N=2 is no stage: policies from N >= 5 score 0-11 % there and an N=2 stage trapped two of five
# runs before the skin (issue 13).
curriculum:
  enabled: true                  # train through the stages (`train` without --segments)
  stages: [5, 10]                # segments per actuator of each stage, rising
  rule: fixed                    # fixed | adaptive | gap (transfer gap, needs eval_every_steps)
  stage_fractions: [5, 1]        # fixed rule: share of the step budget per stage (5/6 at N=5, 1/6 at N=10:
                                 # N=10 trains at half N=5's speed under a pushing policy)
  success_threshold: 0.6         # adaptive: smoothed training success that ends a stage
  window_updates: 5              # adaptive: updates averaged for success and plateau
  plateau_min_gain: 20.0         # adaptive: smoothed return gain (per window) below which a stage has plateaued
  min_stage_fraction: 0.05       # adaptive/gap: shortest stage, fraction of the budget
  max_stage_fraction: 0.45       # adaptive/gap: longest non-final stage, fraction of the budget
  gap_tolerance: 0.1             # gap: leave when current-N success exceeds top-N success by this
  gap_patience_evals: 3          # gap: evaluations over which the top-N return must improve
  gap_plateau_min_gain: 100.0    # gap: top-N return gain (best of the last evals) below which to leave
  restart_lr: false              # with ppo.anneal_lr: at every switch the step size restarts at
                                 # ppo.learning_rate and anneals to 0 over the rest of the run
  # mix: [{5: 0.75, 10: 0.25}, {10: 1.0}]   # optional, one entry per stage: the share of the
                                 # rollout's envs at each N (a mixed-fidelity batch; the stage's N among them)
