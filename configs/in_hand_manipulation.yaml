# In-hand manipulation (SoMoGym's InHandManipulation with its benchmark_run_config.yaml),
# the defaults embedded in the binary. A file given with --config needs only the fields it
# changes.
task: in_hand_manipulation

# One finger (SoMoGym's IHM_finger.yaml in SI units: SoMo's world is 20x, so lengths / 20,
# torques and stiffnesses / 400, masses as they are); the hand is four of it.
arm:
  length_m: 0.1                  # finger length, m (SoMo: actuator_length 2.0)
  actuators: 1                   # one actuator bending about two axes
  radius_m: 0.0085               # half the stadium section's thickness, m (SoMo: 0.34)
  width_m: 0.023                 # the stadium section's width, m (SoMo: 0.46)
  mass_kg: 0.0294                # finger mass without its tip, kg (SoMo: 10 links of 0.00294)
  bending_stiffness_n_m2: 0.00437143   # EI about the bend axis, N m^2 (SoMo: 87.4286 at 5 joints)
  damping_time_s: 0.04           # joint damping / joint stiffness, s (SoMo's finger is undamped)
  max_bend_rad: 3.71732          # bend of a free finger at full torque, rad: 0.1625 N m x L / EI (65 x 5 / 87.4286)
  neutral_axis_offset_m: -0.006  # the bend hinges' line, m along lateral (away from the palm):
                                 # 6 mm toward the palm (SoMo's neutral_axis_offset 0.12)
  side_axis:
    bending_stiffness_n_m2: 0.0207429  # EI about the side axis, N m^2 (SoMo: 414.857 at 5 joints)
    max_bend_rad: 0.783401       # 65 x 5 / 414.857: the same full torque 0.1625 N m on both axes
    layout: coincident           # coincident (both axes at every boundary: 1/N^2) | alternating (SoMo's: 1/N)
  tip:
    radius_m: 0.015              # the fingertip sphere, m (SoMo: 0.3)
    mass_kg: 0.015               # kg
    offset_m: [-0.005, 0.005]    # its centre from the finger's end (lateral, along), m: toward the palm

physics:
  physics_dt_s: auto             # physics step, s (a divisor of env.action_time_s), or auto: the
                                 # largest faithful step measured per N (fidelity --sweep)
  integrator: auto               # euler | implicit | rk4, or auto (measured per N)
  solver_iterations: 100         # constraint solver iterations per step
  solver_tolerance: 1.0e-8       # constraint solver tolerance
  solver: newton                 # newton | pgs | cg (newton: MuJoCo's default, cheapest under contact)
  jacobian: auto                 # dense | sparse | auto (MuJoCo: dense below 60 dofs)
  spring_midpoint: 0.2           # c: Euler's spring acts at (1-c) q_k + c q_k+1 (hinge damping
                                 # + c dt stiffness; vanishes as dt -> 0); the auto table assumes 0.2
                                 # here (the planar tasks' 0.3 left the fingers 0.53 mm off on seeds
                                 # 100-102; 0.2: at most 0.44 on every seed set tried, EXPERIMENTS.md)
  resting_solver: null           # the solver of resting-only steps when resting_island is false
  resting_island: true           # each step's contacts solved over the cube and the fingers touching it
                                 # alone (the cube's 6 dofs while it only rests; the same problem to
                                 # solver_tolerance, without the whole hand's nv x nv Hessian:
                                 # experiments/speed/in_hand_env.sh)
  fold_damping: true             # fold the hinge damping into the mass matrix the contacts are solved
                                 # with (Euler's implicit damping in the contact law too), as pushing does

# How the fingers touch the cube: a skin at fixed arc positions, the same at every N.
contact:
  skin_spheres: 16               # spheres per row along a finger (two rows across the stadium, radius
                                 # 8.5 mm, every L/16 = 6.25 mm of arc) and the fingertip sphere
  timeconst_s: 0.02              # the skin's contact time constant (MuJoCo solref), s
  impedance: [0.95, 0.99]        # the skin's solimp dmin, dmax (impedance at 0 and 1 mm penetration)

env:
  action_time_s: 0.01            # each action is held this long, s
  episode_steps: 100             # action steps per episode
  torque_rate_per_s: 2.0         # torque ramp, fraction of max torque per s (SoMoGym: 130 / 65)
  settle_time_s: 0.5             # zero-action settling of the rest state, s (once per model; SoMoGym's
                                 # reset settles 0.5 s the same way)
  gravity_factor: 1.0            # fraction of 9.81 m/s^2 (SoMoGym: 196.2 in its units)
  block_start_noise_m: 0.0       # the cube starts where SoMoGym's benchmark starts it (no box_start_func)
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
  noise_hold_steps: 10           # env steps each exploration draw is held (1: fresh every step). Under the
                                 # torque ramp (2 % of full torque per step) a fresh draw per step only
                                 # random-walks the applied torque by ~20 % in an episode, and PPO learned
                                 # to retreat from the cube on 3 of 3 tuning seeds; held 10 steps (0.1 s),
                                 # every tuning seed turns the cube by 75k steps (EXPERIMENTS.md, issue 34)
  norm_obs: true                 # running observation normalization (saved with the policy)
  norm_reward: true              # scale rewards by the running return std
  obs_clip: 10.0                 # clip normalized observations to +-this
  reward_clip: 10.0              # clip scaled rewards to +-this
  adam_eps: 1.0e-5               # Adam epsilon

train:
  total_steps: 300000           # env steps to train (--steps): tuning seeds 1-3 passed 90 % at N=10 by
                                 # 51-76k steps with the held noise; 300k leaves 4x that
  segments: 10                   # segments per finger at one fidelity (--segments, or the curriculum off)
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

# The fidelity curriculum: N=5 then 10 learns on every tuning and fresh seed (issue 34), but
# reaches 90 % in 0.74x constant N=10's time only (both learn in the same 50-75k steps; N=5 is
# 1.3-1.6x cheaper per step); N=2 first is untried (EXPERIMENTS.md).
curriculum:
  enabled: true                  # train through the stages (`train` without --segments)
  stages: [5, 10]                # segments per finger of each stage, rising
  rule: fixed                    # fixed | adaptive | gap (transfer gap, needs eval_every_steps)
  stage_fractions: [3, 1]        # fixed rule: share of the step budget per stage (75/25 %)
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
