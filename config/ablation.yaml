# The ablation: the default experiment and, beside it, one scenario per choice on which
# the paper, the authors' code (cececr/RL-IAC-cpp) and other readings differ, each
# switched alone from the default (the paper's reading; README, "Where this
# reproduction departs from the paper").
#
#   snakemake --cores 2 --configfile config/ablation.yaml
#
# runs the default experiment (config/config.yaml; experiment: default, so its runs are
# the same files) and every scenario below: a scenario reruns, under
# results/default/scenarios/<name>/, only the runs its key can change
# (rliac.scenarios.AFFECTS) among those its claims read (not the time-aware planner's,
# which no claim reads unless it stands in), and takes the others from the default
# sweep; a run that only conditional keys reach (learner.one_class_start,
# progress.undefined_f1) is a copy of the default run where its log says they decided
# nothing. `bash bootstrap.sh run` runs this file. Results:
# results/default/tables/ablation.tsv and figures/ablation.png, in the report under
# "Which choices decide which claims". On the small CI building (ci.yaml last, so that
# its experiment name wins):
#
#   snakemake --cores 2 --configfile config/ablation.yaml config/ci.yaml
#
# The time-aware planner (an extension) is the strategy rliac_time_aware of the base
# sweep, never a planner.mode of a configuration, so that a strategy's name always says
# which method ran. Its scenario, time_aware_planner, reruns nothing: it grades the
# claims with the runs of rliac_time_aware read in place of those of rliac_backward
# (results.stand_in); the sweep runs the time-aware planner with progress only, so the
# rows that need RL-IAC backward with another motivation (Fig. 9) are not tested there.
#
# The default experiment has 20 seeds per group; every scenario has 10 (scenarios.seeds),
# and the ablation compares them with the default experiment graded on the same first
# 10 seeds (results/default/scenarios/default/tables/claims.tsv), so that no verdict
# differs by the number of seeds alone. 20 seeds for every scenario would double the
# ablation's runs. The first scenario, other_seeds, changes no choice: it grades the
# default on the other 10 seeds of its sweep (simulation.first_seed), with no run of its
# own, and the sentences count it apart: which verdicts the draw of seeds alone moves
# (over an experiment of fewer seeds, e.g. config/ci.yaml's 2, it makes its seeds from 10
# as runs of the base sweep).
experiment: default

scenarios:
  seeds: 10
  define:
    other_seeds:
      description: >-
        a seed control, not a choice: the default itself on seeds 10-19 of its sweep (no
        run of its own), so that a verdict the draw of 10 seeds alone moves is told apart
      simulation: {first_seed: 10}
    uncertainty_paper:
      description: the uncertainty motivation as printed, mean(-|E - 0.5|)
      progress: {uncertainty: paper}
    epsilon_trip:
      description: RL-IAC's random choice is a trip to a random region, then learn
      simulation: {epsilon_move: trip}
    learn_grabs_fresh:
      description: every learn grabs a new random frame of the region
      simulation: {learn_grabs: fresh}
    learn_grabs_authors:
      description: the authors' code, every displacement followed by a learn
      simulation: {learn_grabs: authors}
    features_4:
      description: 4 candidate features per split (the classical random forest)
      learner: {max_features: 4}
    one_class_train:
      description: the first update trains on one class if that is all there is
      learner: {one_class_start: train}
    error_all_frames:
      description: the overall error over every evaluation frame, corridor included
      results: {overall_error: error_all_frames}
    undefined_f1_repeat:
      description: an undefined region F1 repeats the previous error (authors' code)
      progress: {undefined_f1: repeat}
    gamma_03:
      description: the authors' discount, gamma 0.3
      planner: {gamma: 0.3}
    iac_epsilon_03:
      description: IAC picks a random region 30 % of the time (authors' code)
      simulation: {iac_epsilon: 0.3}
    time_aware_planner:
      description: >-
        RL-IAC backward's planner replaced by the time-aware one (an extension); Fig. 9
        rows not tested: the sweep runs the time-aware planner with progress only
      results: {stand_in: {rliac_backward: rliac_time_aware}}
    each_claim_alone:
      description: >-
        every claim row graded on its own, without the correction for the number of
        rows (Holm's, by default)
      results: {multiple_testing: none}
    unpaired:
      description: >-
        every group a claim compares resampled on its own, not paired by seed (the
        runs of one seed share its random streams)
      results: {pairing: none}
    percentile_interval:
      description: >-
        the claims' p-values and intervals from the plain percentile bootstrap, not
        widened for the number of seeds (the expanded percentile bootstrap)
      results: {interval: percentile}
    ties_first:
      description: >-
        the planner breaks ties by taking learn, then the first action (up): with every
        move tied at 0 the robot takes 'up' for ever
      planner: {ties: first}
    progress_signed:
      description: >-
        the progress reward signed, as Eq. 5 reads literally: once every LP is <= 0 the
        robot never learns again
      progress: {sign: signed}
    progress_clamped:
      description: the progress reward max(LP, 0)
      progress: {sign: clamped}
    rmax_2:
      description: R-MAX ends after 2 frames learnt in a region (the authors' code)
      progress: {rmax_samples: 2}
    travel_distance:
      description: >-
        the moves cost the navigation graph's centroid distance over 0.25 m/s (an
        in-room move a median 3.4 s, cheaper than a stay), not the authors' times per
        kind of move
      simulation: {travel_times: distance}
    # The travel-cost sweep (beyond the paper): every move's time scaled, 1 being the
    # default; tables/travel_sweep.tsv and figures/travel_sweep.png compare RL-IAC with
    # RND, IAC and RND+learn at each scale, and the claim travel-rliac-gain-grows tests
    # the paper's explanation, that RL-IAC's advantage over RND grows with travel cost.
    travel_x0_5:
      description: every travel time x 0.5 (the travel-cost sweep)
      simulation: {travel_scale: 0.5}
    travel_x2:
      description: every travel time x 2 (the travel-cost sweep)
      simulation: {travel_scale: 2.0}
    travel_x4:
      description: every travel time x 4 (the travel-cost sweep)
      simulation: {travel_scale: 4.0}
    # Defined, not run by default: a check of how closely the planner's 1000 simulated
    # episodes approach the exact values, not a choice on which the paper, the authors'
    # code and other readings differ (it changed no verdict on 2026-12-24, README); its
    # 100 runs of RL-IAC are about 7 min of the 2 cores of a Zen 1 machine. Add it to
    # `run` to include it.
    planner_exact:
      description: RL-IAC's planner solved exactly (value iteration), not by 1000 simulated episodes
      planner: {mode: exact}
  run:
    - other_seeds
    - uncertainty_paper
    - epsilon_trip
    - learn_grabs_fresh
    - learn_grabs_authors
    - features_4
    - one_class_train
    - error_all_frames
    - undefined_f1_repeat
    - gamma_03
    - iac_epsilon_03
    - time_aware_planner
    - each_claim_alone
    - unpaired
    - percentile_interval
    - ties_first
    - progress_signed
    - progress_clamped
    - rmax_2
    - travel_distance
    - travel_x0_5
    - travel_x2
    - travel_x4
