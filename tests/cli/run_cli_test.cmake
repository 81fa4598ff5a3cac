# End-to-end test of the qdgrasp program (ctest runs: cmake -DQDGRASP=<exe> -DWORK=<dir> -P this).
# A small run on the built-in models: the files exist and parse, the CSV has one row per grasp
# of the summary, the same seed twice gives the same grasps.csv, bad flags fail with a message.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(qdgrasp_run out seed threads)  # further arguments are passed on to `qdgrasp run`
  execute_process(COMMAND ${QDGRASP} run --hand builtin:parallel --object builtin:box --method contact_me_scs
                          --budget 40 --batch 20 --threads ${threads} --seed ${seed} --out ${out} ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "qdgrasp run failed (${rc}):\n${stdout}\n${stderr}")
  endif()
endfunction()

function(expect_same_file a b why)
  file(SHA256 ${a} ha)
  file(SHA256 ${b} hb)
  if(NOT ha STREQUAL hb)
    message(FATAL_ERROR "${why}: ${a} and ${b} differ")
  endif()
endfunction()

qdgrasp_run(${WORK}/a 3 1)
qdgrasp_run(${WORK}/b 3 2)
foreach(f grasps.csv stats.csv summary.json config.yaml)
  if(NOT EXISTS ${WORK}/a/${f})
    message(FATAL_ERROR "missing ${f}")
  endif()
endforeach()

file(READ ${WORK}/a/summary.json summary)
string(JSON dataset GET "${summary}" dataset_size)
string(JSON evaluations GET "${summary}" evaluations)
string(JSON method GET "${summary}" method)
if(NOT method STREQUAL "contact_me_scs" OR NOT evaluations EQUAL 60)
  message(FATAL_ERROR "summary.json: method ${method}, evaluations ${evaluations} (expected contact_me_scs, 60)")
endif()
file(STRINGS ${WORK}/a/grasps.csv rows)
list(LENGTH rows n)
math(EXPR n "${n} - 1")
if(NOT n EQUAL dataset)
  message(FATAL_ERROR "grasps.csv has ${n} rows, summary.json says ${dataset}")
endif()
list(GET rows 0 header)
foreach(column success fitness dr_score com_x com_y com_z x y z qx qy qz qw synergy q_left_finger_joint)
  if(NOT header MATCHES "(^|,)${column}(,|$)")
    message(FATAL_ERROR "grasps.csv header lacks ${column}: ${header}")
  endif()
endforeach()

# No --batch: the method's own batch, recorded in config.yaml (100 for an explore method, after
# a first batch of explore.first_batch = 30 prior samples).
execute_process(COMMAND ${QDGRASP} run --hand builtin:parallel --object builtin:box --method contact_explore
                        --budget 31 --threads 2 --seed 3 --out ${WORK}/default_batch
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
file(READ ${WORK}/default_batch/config.yaml default_batch_config)
file(READ ${WORK}/default_batch/summary.json default_batch_summary)
string(JSON default_batch_evaluations GET "${default_batch_summary}" evaluations)
# Two generations (stats.csv: a header and two rows) of at least 30 + 100: re-sampling only what is
# missing (explore.resample_missing) keeps every valid candidate, so a batch may hold a few more.
file(STRINGS ${WORK}/default_batch/stats.csv default_batch_rows)
list(LENGTH default_batch_rows default_batch_rows)
if(NOT rc EQUAL 0 OR NOT default_batch_config MATCHES "\nbatch_size: 100\n" OR default_batch_evaluations LESS 130
   OR NOT default_batch_rows EQUAL 3)
  message(FATAL_ERROR "contact_explore without --batch: exit ${rc}, ${default_batch_evaluations} evaluations "
                      "(expected generations of 30 and 100), config.yaml:\n${default_batch_config}\n${stderr}")
endif()

# --evaluations: evaluations.csv holds every evaluation of the run (valid or not), and the run's
# dataset is the same as without it.
qdgrasp_run(${WORK}/e 3 2 --evaluations)
file(READ ${WORK}/e/summary.json esummary)
string(JSON all_evaluations GET "${esummary}" evaluations_all)
file(STRINGS ${WORK}/e/evaluations.csv erows)
list(LENGTH erows en)
math(EXPR en "${en} - 1")
if(NOT en EQUAL all_evaluations)
  message(FATAL_ERROR "evaluations.csv has ${en} rows, summary.json says ${all_evaluations} evaluations")
endif()
expect_same_file(${WORK}/e/grasps.csv ${WORK}/b/grasps.csv "--evaluations changed grasps.csv")
file(STRINGS ${WORK}/e/stats.csv estats)
list(GET estats 0 estats_header)
if(NOT estats_header MATCHES "evaluation_seconds,bookkeeping_seconds,io_seconds,evaluations_reused,cpu_seconds,robust_cells,new_success_cells,new_robust_cells,new_success_cells_per_evaluation,new_success_cells_per_cpu_second,success_poses,candidates_redrawn,candidates_screened,arm_shares,arm_yields$")
  message(FATAL_ERROR "stats.csv header lacks the time or new-cell columns: ${estats_header}")
endif()
string(JSON cells_per_cpu GET "${esummary}" success_cells_per_cpu_second)
string(JSON success_cells GET "${esummary}" success_cells)
if(success_cells GREATER 0 AND NOT cells_per_cpu GREATER 0)
  message(FATAL_ERROR "summary.json: ${success_cells} success cells but success_cells_per_cpu_second ${cells_per_cpu}")
endif()

expect_same_file(${WORK}/a/grasps.csv ${WORK}/b/grasps.csv "same seed, 1 vs 2 threads")

if(PYTHON)
  execute_process(COMMAND ${PYTHON} ${CHECK_H5} ${WORK}/a ${WORK}/b RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "grasps.h5 check failed:\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
else()
  message(STATUS "python3 with h5py not found: the ACRONYM read-back of grasps.h5 is skipped")
endif()
find_program(GNUPLOT gnuplot)
set(pictures grasps.h5)
if(GNUPLOT)
  list(APPEND pictures coverage.png coverage.svg heatmap.png nu_hist.png)
else()
  message(STATUS "gnuplot not found: the pictures are not checked")
endif()
foreach(f ${pictures})
  if(NOT EXISTS ${WORK}/a/${f})
    message(FATAL_ERROR "missing ${f}")
  endif()
endforeach()

# scene.glb is binary glTF; every export format writes its file.
file(READ ${WORK}/a/scene.glb magic LIMIT 4 HEX)
if(NOT magic STREQUAL "676c5446")
  message(FATAL_ERROR "scene.glb does not start with glTF's magic (got ${magic})")
endif()
foreach(format acronym csv isaac_grasp graspnet)
  execute_process(COMMAND ${QDGRASP} export --run ${WORK}/a --format ${format} --out ${WORK}/export_${format}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK}/export_${format})
    message(FATAL_ERROR "qdgrasp export --format ${format} failed:\n${out}${err}")
  endif()
endforeach()
file(STRINGS ${WORK}/export_isaac_grasp isaac REGEX "^  grasp_")
list(LENGTH isaac n_isaac)
if(NOT n_isaac EQUAL dataset)
  message(FATAL_ERROR "isaac_grasp export has ${n_isaac} grasps, the run ${dataset}")
endif()
if(PYTHON)
  execute_process(COMMAND ${PYTHON} -c "import numpy as np; a = np.load('${WORK}/export_graspnet'); assert a.shape == (${dataset}, 17), a.shape; R = a[:, 4:13].reshape(-1, 3, 3); assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3))"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "graspnet export does not load as (N, 17) with rotations:\n${err}")
  endif()
endif()

# evaluate: the centred top grasp of the box (fingers down: quaternion x = 1) survives both shakes.
execute_process(COMMAND ${QDGRASP} evaluate --object builtin:box --frame com --pose 0 0 0.13 1 0 0 0 --json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(JSON status GET "${out}" status)
string(JSON fitness GET "${out}" fitness)
if(NOT rc EQUAL 0 OR NOT status STREQUAL "grasped" OR NOT fitness EQUAL 2)
  message(FATAL_ERROR "qdgrasp evaluate: exit ${rc}, ${out}${err}")
endif()
# evaluate, batch form: a pose table in, the oracle's columns out; the same pose gives the same
# verdict as the single form; a table without a needed column fails naming it.
file(WRITE ${WORK}/poses.csv "id,x,y,z,qx,qy,qz,qw\ntop,0,0,0.13,1,0,0,0\nfar,0,0,0.6,1,0,0,0\n")
execute_process(COMMAND ${QDGRASP} evaluate --object builtin:box --frame com --poses ${WORK}/poses.csv
                        --out ${WORK}/outcomes.csv --threads 2
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(STRINGS ${WORK}/outcomes.csv table)
list(LENGTH table n_table)
if(NOT rc EQUAL 0 OR NOT n_table EQUAL 3)
  message(FATAL_ERROR "qdgrasp evaluate --poses: exit ${rc}, ${n_table} lines:\n${out}${err}")
endif()
list(GET table 0 table_header)
foreach(column id is_valid invalid_reason touched is_success is_robust fitness shake_z_ok shake_rx_ok status q_left_finger_joint)
  if(NOT table_header MATCHES "(^|,)${column}(,|$)")
    message(FATAL_ERROR "evaluate --poses table header lacks ${column}: ${table_header}")
  endif()
endforeach()
list(GET table 1 top_row)
list(GET table 2 far_row)
if(NOT top_row MATCHES ",grasped," OR NOT far_row MATCHES ",no_contact,")
  message(FATAL_ERROR "evaluate --poses rows: ${top_row} / ${far_row}")
endif()
file(WRITE ${WORK}/bad_poses.csv "id,x,y,qx,qy,qz,qw\n0,0,0,1,0,0,0\n")
execute_process(COMMAND ${QDGRASP} evaluate --object builtin:box --poses ${WORK}/bad_poses.csv --out ${WORK}/bad_out.csv
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "no column 'z'" OR EXISTS ${WORK}/bad_out.csv)
  message(FATAL_ERROR "evaluate --poses with a bad table: exit ${rc}, ${err}")
endif()

execute_process(COMMAND ${QDGRASP} list RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "contact_me_scs" OR NOT out MATCHES "builtin:mug")
  message(FATAL_ERROR "qdgrasp list: ${out}")
endif()

# The saved config.yaml alone repeats the run.
execute_process(COMMAND ${QDGRASP} run --config ${WORK}/a/config.yaml --threads 2 --out ${WORK}/again
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run --config <run>/config.yaml failed (exit ${rc})")
endif()
expect_same_file(${WORK}/again/grasps.csv ${WORK}/a/grasps.csv "run --config <run>/config.yaml did not repeat the run")
file(WRITE ${WORK}/bad.yaml "budget: 10\nsigmaa: 0.1\n")

# reference + coverage: a run covers all of a reference made from itself.
execute_process(COMMAND ${QDGRASP} reference --out ${WORK}/ref.csv ${WORK}/a ${WORK}/b RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "qdgrasp reference failed:\n${out}${err}")
endif()
execute_process(COMMAND ${QDGRASP} coverage --run ${WORK}/a --reference ${WORK}/ref.csv RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "qdgrasp coverage failed:\n${out}${err}")
endif()
string(JSON cvg GET "${out}" cvg)
string(JSON size GET "${out}" reference_size)
if(NOT cvg EQUAL 1 OR size EQUAL 0)
  message(FATAL_ERROR "coverage of a run against its own reference: ${out}")
endif()
execute_process(COMMAND ${QDGRASP} run --object builtin:box --budget 20 --batch 20 --seed 3 --reference ${WORK}/ref.csv
                        --out ${WORK}/withref RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
file(READ ${WORK}/withref/summary.json summary)
string(JSON run_cvg GET "${summary}" coverage)
if(NOT rc EQUAL 0 OR run_cvg LESS_EQUAL 0)
  message(FATAL_ERROR "run --reference: exit ${rc}, coverage ${run_cvg}")
endif()

# SIGTERM mid-run: the run stops after the generation in progress, with complete files.
find_program(TIMEOUT timeout)
if(TIMEOUT)
  execute_process(COMMAND ${TIMEOUT} --preserve-status -s TERM 4 ${QDGRASP} run --object builtin:box --budget 1000000
                          --batch 20 --threads 2 --out ${WORK}/interrupted
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 130)
    message(FATAL_ERROR "interrupted run: exit status ${rc}, expected 130")
  endif()
  file(READ ${WORK}/interrupted/summary.json summary)
  string(JSON interrupted GET "${summary}" interrupted)
  string(JSON kept GET "${summary}" dataset_size)
  if(NOT interrupted OR kept EQUAL 0)
    message(FATAL_ERROR "interrupted run: summary says interrupted=${interrupted}, ${kept} grasps")
  endif()
  if(PYTHON)
    execute_process(COMMAND ${PYTHON} ${CHECK_H5} ${WORK}/interrupted RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "interrupted run: grasps.h5 check failed:\n${out}\n${err}")
    endif()
  endif()
  message(STATUS "interrupted run kept ${kept} grasps in valid files")
endif()

# --engine both: Bullet steers (the same grasps as run a), MuJoCo's verdict on every success in two
# more columns and in grasps/qualities/mujoco (skipped in a build without MuJoCo).
execute_process(COMMAND ${QDGRASP} run --hand builtin:parallel --object builtin:box --method contact_me_scs
                        --budget 40 --batch 20 --threads 2 --seed 3 --out ${WORK}/both --engine both
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(NOT rc EQUAL 0 AND "${stderr}" MATCHES "built without MuJoCo")
  message(STATUS "qdgrasp was built without MuJoCo: --engine both skipped")
elseif(NOT rc EQUAL 0)
  message(FATAL_ERROR "qdgrasp run --engine both failed (${rc}):\n${stdout}\n${stderr}")
elseif(PYTHON)
  execute_process(COMMAND ${PYTHON} -c "
import csv, h5py, numpy as np
a = list(csv.reader(open('${WORK}/a/grasps.csv'))); b = list(csv.reader(open('${WORK}/both/grasps.csv')))
assert b[0][-2:] == ['mujoco_status', 'mujoco_fitness'], b[0][-2:]
assert [r[:-2] for r in b] == a, 'the primary engine steers: same rows as the Bullet run'
h = b[0]; ok = h.index('success')
for r in b[1:]:
    assert (r[-2] != '') == (r[ok] == '1'), r
    assert r[-2] in ('', 'grasped', 'no_contact', 'physics_failure'), r[-2]
f = h5py.File('${WORK}/both/grasps.h5')
m = np.array(f['grasps/qualities/mujoco/object_in_gripper']); s = np.array(f['grasps/qualities/bullet/object_in_gripper'])
assert ((m == -1) == (s == 0)).all() and ((m == 0) | (m == 1) | (m == -1)).all()
print(int((m == 1).sum()), 'of', int((s == 1).sum()), 'successes also hold in MuJoCo')
" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "--engine both: check failed:\n${out}\n${err}")
  endif()
  message(STATUS "--engine both: ${out}")
endif()

function(expect_failure pattern)
  execute_process(COMMAND ${QDGRASP} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(rc EQUAL 0)
    message(FATAL_ERROR "qdgrasp ${ARGN}: expected a failure")
  endif()
  if(NOT "${stdout}${stderr}" MATCHES "${pattern}")
    message(FATAL_ERROR "qdgrasp ${ARGN}: message does not match '${pattern}':\n${stdout}${stderr}")
  endif()
endfunction()
expect_failure("unknown method 'nope'" run --method nope --out ${WORK}/c)
expect_failure("budget" run --budget 0 --out ${WORK}/c)
expect_failure("no_such_object" run --object no_such_object --assets ${WORK} --out ${WORK}/c)
expect_failure("pose" evaluate --pose 0 0 0.5)
expect_failure("frame" evaluate --pose 0 0 0.5 0 0 0 1 --frame world)
expect_failure("unknown key 'sigmaa'" run --config ${WORK}/bad.yaml --out ${WORK}/c)
expect_failure("format" export --run ${WORK}/a --format pdf)
expect_failure("engine" run --engine physx --out ${WORK}/c)
expect_failure("run" coverage --run ${WORK}/does_not_exist --reference ${WORK}/ref.csv)
# A preset without its URDF: the error says which file it expects, how to point at it, and which
# upstream package provides it; `list` says the same per preset.
expect_failure("grippers/panda_2f/panda_gripper.urdf.*QDGRASP_ASSETS.*franka_description"
               run --hand panda_2f --assets ${WORK}/no_assets --out ${WORK}/c)
execute_process(COMMAND ${QDGRASP} list --assets ${WORK}/no_assets RESULT_VARIABLE rc OUTPUT_VARIABLE listed)
if(NOT rc EQUAL 0 OR NOT listed MATCHES "builtin:parallel +usable" OR NOT listed MATCHES "panda_2f +not usable: "
   OR NOT listed MATCHES "allegro_hand_description")
  message(FATAL_ERROR "qdgrasp list does not say which presets are usable:\n${listed}")
endif()
# A bare mesh (the run's own exported OBJ) takes --mass, or a mass from a density (the default
# one said aloud); a mesh far smaller than the hand is warned about, one below 1 mm (--units mm
# on a mesh in metres) refused; --mass on a built-in model is refused; the mass goes to
# config.yaml, which repeats the run.
execute_process(COMMAND ${QDGRASP} evaluate --object ${WORK}/a/meshes/box.obj --scale 0.05 --pose 0 0 0.5 0 0 0 1
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(NOT rc EQUAL 0 OR NOT stderr MATCHES "kg from a density of 500 kg/m\\^3.*default density"
   OR NOT stderr MATCHES "far smaller than the hand can hold")
  message(FATAL_ERROR "a bare mesh without a mass, scaled down: exit ${rc}, no density notice or size warning:\n${stderr}")
endif()
expect_failure("box.obj: the object is .* m, smaller than 0.001 m on its longest side.*--units"
               evaluate --object ${WORK}/a/meshes/box.obj --units mm --pose 0 0 0.5 0 0 0 1)
expect_failure("object_mass: must be >= 0 \\(kg\\), got -1" run --object ${WORK}/a/meshes/box.obj --mass -1 --out ${WORK}/c)
expect_failure("--density, --scale and --units apply to a bare mesh" run --object builtin:mug --units mm --out ${WORK}/c)
expect_failure("apply to a bare mesh" run --object builtin:box --mass 0.2 --out ${WORK}/c)
foreach(args "--object;${WORK}/a/meshes/box.obj;--mass;0.2;--scale;1.0;--budget;40;--batch;20;--out;${WORK}/mesh"
             "--config;${WORK}/mesh/config.yaml;--out;${WORK}/mesh_again")
  execute_process(COMMAND ${QDGRASP} run ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "qdgrasp run ${args} failed (${rc}):\n${stdout}\n${stderr}")
  endif()
  file(READ ${WORK}/mesh/config.yaml mesh_config)
  if(NOT mesh_config MATCHES "object_mass: 0.2")
    message(FATAL_ERROR "config.yaml does not keep --mass:\n${mesh_config}")
  endif()
endforeach()
expect_same_file(${WORK}/mesh/grasps.csv ${WORK}/mesh_again/grasps.csv "a bare-mesh run repeated from its config.yaml")
# The budget is checked after a generation (the seed's loop): the summary says so.
string(JSON budget_means GET "${summary}" budget_means)
if(NOT budget_means MATCHES "passes the budget")
  message(FATAL_ERROR "summary.json budget_means: ${budget_means}")
endif()
message(STATUS "qdgrasp end-to-end: ${dataset} grasps, identical with 1 and 2 threads")
