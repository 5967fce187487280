# Smoke runs of the scene programs (label `smoke`): small enough for CI, checking that each
# program runs, writes its summary, and refuses bad input with a message naming the flag.

# settle: a few hundred spheres, a fixed number of steps; the summary must hold the contract keys.
bdem_add_example_smoke_test(NAME settle_small
  COMMAND sh -c "$<TARGET_FILE:settle> --out out --particles 300 --steps 3000 --threads 2 --vtk-every 1000 --quiet && for k in particles bonds steps time_step_s wall_seconds threads version particle_steps_per_second mean_coordination solid_fraction kinetic_energy_j; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && test -s out/vtk/settle.pvd && test -s out/settle.csv && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# Bad input exits non-zero with a message naming the parameter and its range.
foreach(_case
    "negative_particles|--particles -5|--particles"
    "unknown_flag|--partcles 5|did you mean '--particles'"
    "bad_number|--density 12abc|--density"
    "zero_density|--density 0|--density"
    "restitution_above_one|--restitution 1.5|--restitution"
    "radius_order|--radius-min 2e-3 --radius-max 1e-3|radius_max"
    "unstable_time_step|--time-step 1e-3 --steps 1|exceeds the stable limit"
    "missing_packing|--packing /nonexistent/file.txt|cannot read packing file"
    "unwritable_out|--out /proc/version/sub|cannot be written")
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _args)
  list(GET _parts 2 _expect)
  bdem_add_example_smoke_test(NAME settle_bad_${_name}
    COMMAND sh -c "$<TARGET_FILE:settle> --out out ${_args} --quiet 2> err.txt; rc=$?; cat err.txt; [ $rc -ne 0 ] && grep -qF -e \"${_expect}\" err.txt && ! test -e out/summary.json.tmp && echo bad-input-ok"
    PASS_REGULAR_EXPRESSION "bad-input-ok")
endforeach()

# rock_test: a small uniaxial test with the shipped bond model (gap bonds, stress-free) on an
# 8 x 8 x 16 mm prism; it must fail with a finite peak and write the summary contract.
bdem_add_example_smoke_test(NAME rock_test_uniaxial_small
  COMMAND sh -c "$<TARGET_FILE:rock_test> --test uniaxial --out out --width 0.008 --radius-min 0.6e-3 --radius-max 1.0e-3 --strain-rate 40 --relax-steps 1000 --threads 2 --quiet && for k in ucs_pa youngs_modulus_pa strain_at_peak broken_bonds compressive_failure_fraction residual_stress_pa particles bonds steps time_step_s wall_seconds threads version; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# rock_test --test tension: direct tension of the same small prism (grips at both ends); the
# summary carries the tensile strength and the compressive share of the breaks.
bdem_add_example_smoke_test(NAME rock_test_tension_small
  COMMAND sh -c "$<TARGET_FILE:rock_test> --test tension --out out --width 0.008 --radius-min 0.6e-3 --radius-max 1.0e-3 --packing-rate-radius 0 --strain-rate 40 --relax-steps 1000 --threads 2 --quiet && for k in tensile_strength_pa peak_force_n youngs_modulus_pa strain_at_peak broken_bonds compressive_failure_fraction class_ii particles bonds steps wall_seconds; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && grep -q '\"stopped_by\": \"failure\"' out/summary.json && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# rock_test --time-step-method spectral: the same small test at 0.9 x the spectral step with
# allowance; the summary names the method and its time step is above 0.9 x the guard's (the
# exact ratio is checked by tests/unit/test_spectral_scenes.cpp).
bdem_add_example_smoke_test(NAME rock_test_uniaxial_spectral_small
  COMMAND sh -c "$<TARGET_FILE:rock_test> --test uniaxial --out out --width 0.008 --radius-min 0.6e-3 --radius-max 1.0e-3 --strain-rate 40 --relax-steps 1000 --time-step-method spectral --threads 2 --quiet && grep -q '\"time_step_method\": \"spectral\"' out/summary.json && awk -F': ' '/\"time_step_s\"/ { dt = $2 + 0 } /\"critical_time_step_s\"/ { dc = $2 + 0 } END { exit !(dt > 1.0 * dc) }' out/summary.json && grep -q '\"ucs_pa\"' out/summary.json && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# rock_test beyond the seed: the same small test with shear bonds and friction (guard step), with
# shear breaks in the summary.
bdem_add_example_smoke_test(NAME rock_test_uniaxial_shear_bonds_small
  COMMAND sh -c "$<TARGET_FILE:rock_test> --test uniaxial --out out --width 0.008 --radius-min 0.6e-3 --radius-max 1.0e-3 --strain-rate 40 --relax-steps 1000 --time-step-method guard --bond-shear-stiffness-ratio 0.3 --bond-cohesion-ratio 0.3 --bond-friction 0.5 --friction 0.5 --threads 2 --quiet && awk -F': ' '/\"param_bond_shear_stiffness_ratio\"/ { r = $2 + 0 } /\"shear_breaks\"/ { n = $2 + 0 } END { exit !(n > 0 && r > 0.29 && r < 0.31) }' out/summary.json && grep -q '\"ucs_pa\"' out/summary.json && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

foreach(_case
    "shear_bonds_spectral|--bond-shear-stiffness-ratio 0.3|--time-step-method guard"
    "negative_friction|--friction -0.5 --time-step-method guard|--friction"
    "unknown_test|--test shear|--test"
    "unknown_time_step_method|--time-step-method fast|--time-step-method"
    "zero_recheck_fraction|--time-step-method spectral --spectral-recheck-fraction 0|--spectral-recheck-fraction"
    "negative_width|--width -0.01|--width"
    "unknown_flag|--widht 0.01|did you mean '--width'"
    "missing_packing|--load-packing /nonexistent/p.txt|/nonexistent/p.txt"
    "grips_without_gauge|--test tension --width 0.008 --radius-min 0.6e-3 --radius-max 1.0e-3 --grip-length 0.01|'grip_length'"
    "jaws_not_brazilian|--test uniaxial --jaw-angle 10|--jaw-angle applies to --test brazilian"
    "jaw_angle_too_large|--test brazilian --jaw-angle 60|--jaw-angle")
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _args)
  list(GET _parts 2 _expect)
  bdem_add_example_smoke_test(NAME rock_test_bad_${_name}
    COMMAND sh -c "$<TARGET_FILE:rock_test> --out out ${_args} --quiet 2> err.txt; rc=$?; cat err.txt; [ $rc -ne 0 ] && grep -qF -e \"${_expect}\" err.txt && echo bad-input-ok"
    PASS_REGULAR_EXPRESSION "bad-input-ok")
endforeach()

# stone_crushing: one small stone (~100 particles) and a series of 3 stones of ~60 particles
# (Weibull keys); both must write the summary contract of the crushing issue.
bdem_add_example_smoke_test(NAME stone_crushing_single_small
  COMMAND sh -c "$<TARGET_FILE:stone_crushing> --out out --particles 100 --platen-speed 0.5 --relax-steps 500 --threads 1 --quiet && for k in failure_force_n platen_distance_at_failure_m sigma_char_pa area_upper_m2 area_lower_m2 p_min_pa p_avg_pa breakage_strain compressive_failure_fraction compressive_failure_fraction_test particles bonds failed stopped_by; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && test -s out/force_displacement.csv && test -s out/vtk/stone_initial.vtu && test -s out/vtk/stone_final.vtu && grep -q 'NumberOfCells=\"2\"' out/vtk/platens_final.vtu && test -s out/vtk/platens_initial.vtu && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")
# the same stone between platens with friction 0.5 (beyond the seed): it fails, the summary says
# so, and the force history differs from the frictionless one
bdem_add_example_smoke_test(NAME stone_crushing_platen_friction_small
  COMMAND sh -c "$<TARGET_FILE:stone_crushing> --out out --particles 100 --platen-speed 0.5 --relax-steps 500 --threads 1 --quiet && $<TARGET_FILE:stone_crushing> --out fric --particles 100 --platen-speed 0.5 --relax-steps 500 --platen-friction 0.5 --threads 1 --quiet && grep -q '\"platen_friction\": 0.5' fric/summary.json && grep -q '\"platen_friction\": 0.0' out/summary.json && grep -q '\"failure_force_n\"' fric/summary.json && ! cmp -s out/force_displacement.csv fric/force_displacement.csv && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")
bdem_add_example_smoke_test(NAME stone_crushing_series_small
  COMMAND sh -c "$<TARGET_FILE:stone_crushing> --out out --stones 3 --particles 60 --platen-speed 0.5 --relax-steps 300 --threads 2 --quiet && for k in sigma_char_sigma0_pa sigma_char_weibull_modulus sigma_char_r_squared p_min_sigma0_pa p_min_weibull_modulus p_min_r_squared p_avg_sigma0_pa p_avg_weibull_modulus p_avg_r_squared mean_contact_area_m2 mean_breakage_strain pooled_compressive_failure_fraction pooled_compressive_failure_fraction_test; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && test -s out/weibull.csv && test -s out/series.csv && test -s out/stone_02/summary.json && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

foreach(_case
    "negative_speed|--platen-speed -0.1|--platen-speed"
    "negative_platen_friction|--platen-friction -0.1|--platen-friction"
    "unknown_time_step_method|--time-step-method fast|--time-step-method"
    "too_few_particles|--particles 3|--particles"
    "bad_aspect|--aspect-ba 1.5|--aspect-ba"
    "zero_stones|--stones 0|--stones"
    "unknown_flag|--particels 300|did you mean '--particles'"
    "unwritable_out|--out /proc/version/sub|cannot be written")
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _args)
  list(GET _parts 2 _expect)
  bdem_add_example_smoke_test(NAME stone_crushing_bad_${_name}
    COMMAND sh -c "$<TARGET_FILE:stone_crushing> --out out ${_args} --quiet 2> err.txt; rc=$?; cat err.txt; [ $rc -ne 0 ] && grep -qF -e \"${_expect}\" err.txt && ! test -e out/summary.json && echo bad-input-ok"
    PASS_REGULAR_EXPRESSION "bad-input-ok")
endforeach()

# settle checkpoints (docs/checkpoint.md): a restart from a middle checkpoint ends exactly like the
# uninterrupted run, SIGTERM writes a checkpoint that a restart finishes, bad restarts are refused
# with exit 2 and a message naming --restart, before any output is written.
foreach(_mode restart until_rest sigterm bad_missing bad_garbage bad_truncated bad_combined)
  bdem_add_example_smoke_test(NAME settle_checkpoint_${_mode}
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/settle_checkpoint.sh" "$<TARGET_FILE:settle>" ${_mode}
    PASS_REGULAR_EXPRESSION "checkpoint-ok")
endforeach()

# rock_test and stone_crushing checkpoints (docs/checkpoint.md): restarts from a checkpoint of the
# relaxation and of the loading end exactly like the uninterrupted run (summary, CSV, VTK), SIGTERM
# writes a checkpoint that a restart finishes identically (also with shear bonds and friction), bad restarts and the unsupported
# combinations (--test friction, series) are refused with exit 2; a series resumes by keeping the
# stones that have a summary.
foreach(_mode restart restart_triaxial restart_shear sigterm bad_missing bad_combined refused)
  bdem_add_example_smoke_test(NAME rock_test_checkpoint_${_mode}
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/scene_checkpoint.sh" rock_test "$<TARGET_FILE:rock_test>" ${_mode}
    PASS_REGULAR_EXPRESSION "checkpoint-ok")
endforeach()
foreach(_mode restart sigterm bad_missing bad_combined refused resume_series)
  bdem_add_example_smoke_test(NAME stone_crushing_checkpoint_${_mode}
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/scene_checkpoint.sh" stone_crushing "$<TARGET_FILE:stone_crushing>" ${_mode}
    PASS_REGULAR_EXPRESSION "checkpoint-ok")
endforeach()

# oedometer: 6 stones of ~30 particles (two packings of 3), sedimented, compacted, converted and loaded to 2 MPa at a
# fast ramp; the summary must hold the oedometer keys and the CSVs must be written. Bad input:
# exit 2 naming the flag (an unwritable output folder: exit 1, as in the other programs).
bdem_add_example_smoke_test(NAME oedometer_small
  COMMAND sh -c "$<TARGET_FILE:oedometer> --out out --stones 6 --stones-per-packing 3 --particles 30 --grid-gap 0.02 --max-stress 2e6 --stress-rate 1e9 --compaction-max-time 0.02 --relax-time 1e-4 --threads 1 --quiet && for k in yield_stress_pa yielded strain_at_max_stress runaway_detected runaway_target_stress_pa max_filtered_stress_pa strain_at_max_filtered_stress broken_bonds_total stones_intact_fraction solid_fraction stones_per_side coordination sediment_at_rest stones_per_packing relax_wall_seconds loading_ramp_wall_seconds bonded_wall_seconds particles bonds steps time_step_s wall_seconds threads version; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && test -s out/loading.csv && test -s out/fragments.csv && test -s out/stones.csv && test -s out/vtk/final.vtu && test -s out/vtk/aggregate_converted.vtu && grep -q 'NumberOfCells=\"6\"' out/vtk/walls_final.vtu && test -s out/vtk/walls_converted.vtu && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# the same by inflation (scenes/oedometer.hpp, step 1'): the stones grow from a dilute cubic grid
# without gravity until the wall stress rises, then the compaction and loading as above
# the same aggregate's bonded phase with friction 0.5 between the stones and 0.25 at the walls
# (beyond the seed: spheres without spin, BondedFrictionSim)
bdem_add_example_smoke_test(NAME oedometer_friction_small
  COMMAND sh -c "$<TARGET_FILE:oedometer> --out out --stones 6 --stones-per-packing 3 --particles 30 --grid-gap 0.02 --max-stress 2e6 --stress-rate 1e9 --compaction-max-time 0.02 --relax-time 1e-4 --friction 0.5 --wall-friction 0.25 --threads 1 --quiet && grep -q '\"friction\": 0.5' out/summary.json && grep -q '\"wall_friction\": 0.25' out/summary.json && for k in yield_stress_pa strain_at_max_stress broken_bonds_total stones_intact_fraction param_tangential_stiffness_ratio; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && test -s out/loading.csv && test -s out/fragments.csv && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")
bdem_add_example_smoke_test(NAME oedometer_inflation_small
  COMMAND sh -c "$<TARGET_FILE:oedometer> --out out --stones 6 --stones-per-packing 3 --particles 30 --grid-gap 0.02 --generation inflation --inflation-rate 3 --inflation-hold-time 0.05 --max-stress 2e6 --stress-rate 1e9 --compaction-max-time 0.02 --relax-time 1e-4 --threads 1 --quiet && for k in inflation_growth_factor inflation_start_solid_fraction inflation_wall_stress_pa inflation_probes inflation_steps solid_fraction coordination yield_stress_pa; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && grep -q '\"generation_method\": \"inflation\"' out/summary.json && grep -q '\"inflation_jammed\": true' out/summary.json && test -s out/loading.csv && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

foreach(_case
    "zero_stones|--stones 0|--stones"
    "too_few_particles|--particles 3|--particles"
    "negative_rate|--stress-rate -1e6|--stress-rate"
    "negative_stone_size|--stone-size -0.05|--stone-size"
    "max_below_compaction|--max-stress 1e5|max_stress"
    "box_too_small|--box-width 0.01|box_width"
    "bad_dt_fraction|--dt-fraction 2|--dt-fraction"
    "bad_strength_scale|--strength-scale 0|--strength-scale"
    "zero_stones_per_packing|--stones-per-packing 0|--stones-per-packing"
    "negative_wall_speed|--max-wall-speed -1|--max-wall-speed"
    "wait_lag_fraction_one|--wait-lag-fraction 1|--wait-lag-fraction"
    "unknown_generation|--generation shaking|--generation"
    "inflation_with_box_width|--generation inflation --box-width 0.3|box_width"
    "negative_inflation_rate|--generation inflation --inflation-rate -1|--inflation-rate"
    "negative_friction|--friction -0.5|--friction"
    "negative_wall_friction|--wall-friction -0.5|--wall-friction"
    "bad_tangential_ratio|--friction 0.5 --tangential-stiffness-ratio 2|--tangential-stiffness-ratio"
    "unknown_flag|--stonse 8|did you mean '--stones'"
    "missing_aggregate|--assembly-in /nonexistent/agg-compacted.bin|--assembly-in"
    "unwritable_out|--out /proc/version/sub|cannot be written")
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _args)
  list(GET _parts 2 _expect)
  bdem_add_example_smoke_test(NAME oedometer_bad_${_name}
    COMMAND sh -c "$<TARGET_FILE:oedometer> --out out --stones 2 --particles 20 ${_args} --quiet 2> err.txt; rc=$?; cat err.txt; { [ $rc -eq 2 ] || { [ ${_name} = unwritable_out ] && [ $rc -ne 0 ]; }; } && grep -qF -e \"${_expect}\" err.txt && ! test -e out/summary.json && echo bad-input-ok"
    PASS_REGULAR_EXPRESSION "bad-input-ok")
endforeach()

# sleeper: 6 stones of ~30 particles in a 1.5 W x W box, sedimented, compacted, converted, the lid
# taken away and the sleeper pressed in to 3 % strain; the summary must hold the sleeper keys and the
# CSV and VTK files must be written. Bad input: a clear message naming the parameter, exit status 2,
# no summary.
bdem_add_example_smoke_test(NAME sleeper_small
  COMMAND sh -c "$<TARGET_FILE:sleeper> --out out --stones 6 --particles 30 --grid-gap 0.02 --compaction-max-time 0.02 --settle-time 0.005 --max-strain 0.03 --threads 1 --quiet && for k in max_stress_pa strain_at_max_stress first_peak_stress_pa first_peak_strain final_stress_pa broken_bonds_total breaks_under_sleeper_fraction stones_intact_fraction kinetic_to_work_max max_sleeper_overlap_over_radius sleeper_length_m box_length_m bed_height_m loading_steps time_step_s wall_seconds threads version; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && grep -q '\"stopped_by\": \"max_strain\"' out/summary.json && test -s out/loading.csv && test -s out/vtk/settled.vtu && test -s out/vtk/final.vtu && test -s out/vtk/walls_settled.vtu && test -s out/vtk/walls_final.vtu && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# the sleeper's bed by inflation (the seed's method for this test)
bdem_add_example_smoke_test(NAME sleeper_inflation_small
  COMMAND sh -c "$<TARGET_FILE:sleeper> --out out --stones 6 --particles 30 --grid-gap 0.02 --generation inflation --inflation-rate 3 --inflation-hold-time 0.05 --compaction-max-time 0.02 --settle-time 0.005 --max-strain 0.02 --threads 1 --quiet && grep -q '\"generation_method\": \"inflation\"' out/summary.json && grep -q '\"inflation_jammed\": true' out/summary.json && grep -q '\"stopped_by\": \"max_strain\"' out/summary.json && test -s out/loading.csv && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# the seed's own procedure: the inflated bed converted at once (--compact-bed=false, no lid
# compaction); the saved inflated bed loaded again gives the same indentation bit for bit, and it
# is refused as a compacted bed
bdem_add_example_smoke_test(NAME sleeper_inflation_direct_small
  COMMAND sh -c "$<TARGET_FILE:sleeper> --out out --stones 6 --particles 30 --grid-gap 0.02 --generation inflation --inflation-rate 3 --inflation-hold-time 0.05 --compact-bed=false --assembly-out out/bed --settle-time 0.005 --max-strain 0.02 --threads 1 --quiet && grep -q '\"bed_compacted\": false' out/summary.json && grep -q '\"inflation_jammed\": true' out/summary.json && grep -q '\"stopped_by\": \"max_strain\"' out/summary.json && test -s out/bed-inflated.bin && ! test -e out/bed-compacted.bin && $<TARGET_FILE:sleeper> --out again --assembly-in out/bed-inflated.bin --compact-bed=false --settle-time 0.005 --max-strain 0.02 --threads 1 --quiet && cmp out/loading.csv again/loading.csv && { $<TARGET_FILE:sleeper> --out refused --assembly-in out/bed-inflated.bin --quiet 2> err.txt; test $? -eq 2; } && grep -qF 'expected compacted' err.txt && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# the sleeper on rigid, frictional stones (beyond the seed, scenes/rigid_sleeper.hpp): the same
# tiny bed, its stones kept rigid with friction 0.5 between them and 0.25 at the walls; the summary
# must hold the rigid keys, the CSV the particle forces
bdem_add_example_smoke_test(NAME sleeper_rigid_friction_small
  COMMAND sh -c "$<TARGET_FILE:sleeper> --out out --stones 6 --particles 30 --grid-gap 0.02 --compaction-max-time 0.02 --settle-time 0.005 --max-strain 0.03 --rigid-stones --friction 0.5 --wall-friction 0.25 --threads 1 --quiet && grep -q '\"rigid_stones\": true' out/summary.json && grep -q '\"friction\": 0.5' out/summary.json && grep -q '\"wall_friction\": 0.25' out/summary.json && grep -q '\"sleeper_friction\": 0.25' out/summary.json && grep -q '\"stopped_by\": \"max_strain\"' out/summary.json && for k in max_stress_pa first_peak_stress_pa final_stress_pa max_particle_force_n mean_bond_tensile_strength_n time_step_min_s kinetic_to_work_max; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && head -1 out/loading.csv | grep -q max_particle_force_n && test -s out/vtk/settled.vtu && test -s out/vtk/final.vtu && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

# the bonded stones with friction 0.5 between them, 0.25 at the walls and 0.5 at the sleeper
# (beyond the seed, SleeperFrictionRun: spheres without spin); the same tiny bed as sleeper_small,
# the summary must say so
bdem_add_example_smoke_test(NAME sleeper_bonded_friction_small
  COMMAND sh -c "$<TARGET_FILE:sleeper> --out out --stones 6 --particles 30 --grid-gap 0.02 --compaction-max-time 0.02 --settle-time 0.005 --max-strain 0.03 --friction 0.5 --wall-friction 0.25 --sleeper-friction 0.5 --threads 1 --quiet && grep -q '\"rigid_stones\": false' out/summary.json && grep -q '\"friction\": 0.5' out/summary.json && grep -q '\"wall_friction\": 0.25' out/summary.json && grep -q '\"sleeper_friction\": 0.5' out/summary.json && grep -q '\"stopped_by\": \"max_strain\"' out/summary.json && for k in max_stress_pa first_peak_stress_pa broken_bonds_total stones_intact_fraction time_step_s param_tangential_stiffness_ratio; do grep -q \"\\\"$k\\\"\" out/summary.json || { echo missing $k; exit 1; }; done && test -s out/loading.csv && test -s out/vtk/final.vtu && echo smoke-ok"
  PASS_REGULAR_EXPRESSION "smoke-ok")

foreach(_case
    "direct_sedimented|--compact-bed=false|--compact-bed"
    "zero_sleeper|--sleeper-length-ratio 0|--sleeper-length-ratio"
    "full_sleeper|--sleeper-length-ratio 1|--sleeper-length-ratio"
    "negative_rate|--strain-rate -0.5|--strain-rate"
    "bad_ratio|--box-length-ratio 0|--box-length-ratio"
    "bad_wall_stiffness|--wall-stiffness-factor 0|--wall-stiffness-factor"
    "missing_bed|--assembly-in /nonexistent/bed.bin|/nonexistent/bed.bin"
    "negative_friction|--friction -0.5|--friction"
    "large_wall_friction|--wall-friction 11|--wall-friction"
    "bad_sleeper_friction|--sleeper-friction -0.5|sleeper_friction"
    "rigid_checkpoint|--rigid-stones --checkpoint-every 100|--checkpoint-every")
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _args)
  list(GET _parts 2 _expect)
  bdem_add_example_smoke_test(NAME sleeper_bad_${_name}
    COMMAND sh -c "$<TARGET_FILE:sleeper> --out out --stones 2 --particles 20 ${_args} --quiet 2> err.txt; rc=$?; cat err.txt; [ $rc -eq 2 ] && grep -qF -e \"${_expect}\" err.txt && ! test -e out/summary.json && echo bad-input-ok"
    PASS_REGULAR_EXPRESSION "bad-input-ok")
endforeach()

# sleeper checkpoints (docs/checkpoint.md): a tiny bed (6 stones of ~30 particles, ~15 s in all,
# most of it making the stones); restarts from the settling (2 threads), from late in the
# indentation and after SIGTERM (and, with --friction 0.5, from the settling and the indentation)
# end exactly like the uninterrupted runs (CSV, summary, VTK); bad
# restarts (a parameter flag, the --assembly-out file, a missing file, an oedometer checkpoint)
# are refused with exit 2 before anything is written.
bdem_add_example_smoke_test(NAME sleeper_checkpoint
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/sleeper_checkpoint.sh" "$<TARGET_FILE:sleeper>" "$<TARGET_FILE:oedometer>"
  PASS_REGULAR_EXPRESSION "checkpoint-ok")

# oedometer checkpoints (docs/checkpoint.md): a tiny aggregate (2 stones of ~20 particles, ~8 s
# in all, most of it making the stones) loaded with checkpoints; the loading from its saved
# aggregate without checkpoints, restarts from the hold (2 threads) and from late in the loading,
# and the restarts after SIGTERM in the loading and in the compaction end exactly like the
# uninterrupted runs (CSV, summary, VTK); bad restarts (missing file, parameter flags,
# checkpoints of stone_crushing and settle, the --assembly-out file) are refused with exit 2
# before anything is written; an aggregate by inflation restarts from its start grid and from
# the inflated aggregate exactly; with --friction 0.5 the restarts from the hold and the loading
# end like the uninterrupted run.
foreach(_mode restart friction inflation bad_missing bad_combined bad_foreign)
  bdem_add_example_smoke_test(NAME oedometer_checkpoint_${_mode}
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/oedometer_checkpoint.sh" "$<TARGET_FILE:oedometer>" ${_mode}
            "$<TARGET_FILE:stone_crushing>" "$<TARGET_FILE:settle>"
    PASS_REGULAR_EXPRESSION "checkpoint-ok")
endforeach()

# The programs behind docs/speed-vs-error.md: the collision against the exact law (physics
# tolerances in the script), its bad input, settle in float (with a checkpoint restart) and
# stone_sweep's --settings check. Each takes well under a second.
foreach(_case "collision_physics|collision" "collision_bad|collision" "settle_float|settle" "stone_sweep_bad|stone_sweep")
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _mode)
  list(GET _parts 1 _prog)
  bdem_add_example_smoke_test(NAME speed_error_${_mode}
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/speed_error_programs.sh" ${_mode} "$<TARGET_FILE:${_prog}>"
    PASS_REGULAR_EXPRESSION "speed-error-ok")
endforeach()

# aggregate_triaxial (scenes/aggregate_triaxial.hpp): a tiny aggregate made and compacted by the
# oedometer (~8 s), sheared to 5 % at 2 1/s (~1 s); summary keys, a positive peak angle, the
# CSV; bad input refused with exit 2 before anything is written.
bdem_add_example_smoke_test(NAME aggregate_triaxial_small
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/aggregate_triaxial.sh" "$<TARGET_FILE:aggregate_triaxial>" "$<TARGET_FILE:oedometer>"
  PASS_REGULAR_EXPRESSION "triaxial-ok")
