// qdgrasp: the command-line program, thin over the library (docs/program.md). This file holds
// the command line; each subcommand lives in its own file (commands.hpp).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/version.hpp"
#include "commands.hpp"

using namespace qdgrasp;
using namespace qdgrasp::program;
namespace fs = std::filesystem;

namespace {

/// --units: the scale that turns a mesh's lengths into metres.
double unit_scale(const std::string& units) { return units == "mm" ? 0.001 : units == "cm" ? 0.01 : 1.0; }

const std::string kVersion = std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                             std::to_string(kVersionPatch);

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"qdgrasp: 6-DoF grasp datasets by Quality-Diversity search with physics evaluation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersion);

  // `run`: flags override the --config file, which overrides the paper's defaults.
  io::RunConfig rc;
  rc.search.threads = 0;  // all cores unless told otherwise (results do not depend on it)
  std::string config_file, out_dir, method = rc.search.method.name;
  CLI::App* run_cmd = app.add_subcommand("run", "search grasps for a hand and an object, write the dataset");
  run_cmd->add_option("--config", config_file, "run configuration (YAML; a run's config.yaml repeats it)")
      ->check(CLI::ExistingFile);
  auto* o_hand = run_cmd->add_option("--hand", rc.hand, "builtin:parallel, a preset name, or a description .yaml")->capture_default_str();
  auto* o_object = run_cmd->add_option("--object", rc.object, "builtin:<name>, a name under <assets>/objects, or a URDF / mesh file")
      ->capture_default_str();
  auto* o_mass = run_cmd->add_option("--mass", rc.object_mass, "a bare mesh object's mass (kg; an object URDF brings its own)");
  auto* o_scale = run_cmd->add_option("--scale", rc.object_scale, "a bare mesh object's uniform scale (0.001 for millimetres)");
  auto* o_density = run_cmd->add_option("--density", rc.object_density,
                                        "a bare mesh object's density (kg/m^3) when no --mass is given (default 500, with a notice)");
  std::string units;
  auto* o_units = run_cmd->add_option("--units", units, "a bare mesh's length unit: mm, cm or m (sets --scale)")
      ->check(CLI::IsMember({"mm", "cm", "m"}))->excludes(o_scale);
  auto* o_method = run_cmd->add_option("--method", method, "a method (qdgrasp list): the paper's, or qdgrasp's *_explore")->capture_default_str();
  auto* o_budget = run_cmd->add_option("--budget", rc.search.budget, "valid evaluations")->capture_default_str()->check(CLI::PositiveNumber);
  auto* o_threads = run_cmd->add_option("--threads", rc.search.threads, "evaluation threads (0 = all cores)")->capture_default_str();
  auto* o_seed = run_cmd->add_option("--seed", rc.search.seed, "seed of everything random")->capture_default_str();
  run_cmd->add_option("--out", out_dir, "run folder (default runs/<method>_seed<seed>)");
  std::string resume_dir;
  auto* o_resume = run_cmd->add_option("--resume", resume_dir,
                                       "continue the run of this folder from its checkpoint (after a kill, a crash or "
                                       "Ctrl-C): the same dataset as a run never interrupted; only --threads and a larger "
                                       "--budget (to extend a run, finished or not) may be given")
      ->check(CLI::ExistingDirectory);
  auto* o_assets = run_cmd->add_option("--assets", rc.assets, "assets folder (presets' URDFs, named objects); default $QDGRASP_ASSETS")->capture_default_str();
  auto* o_dr = run_cmd->add_option("--dr-trials", rc.physics.domain_randomisation.trials, "domain-randomised trials per successful grasp")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  auto* o_batch = run_cmd->add_option("--batch", rc.search.batch_size,
                                      "population / offspring size (default: the method's, 500 for the paper's methods, "
                                      "100 for the *_explore methods)")->check(CLI::PositiveNumber);
  auto* o_reference = run_cmd->add_option("--reference", rc.reference, "reference set (x,y,z,fitness CSV): coverage per generation")
      ->check(CLI::ExistingFile);
  auto* o_reference_frame = run_cmd->add_option("--reference-frame", rc.reference_frame,
                                                "frame of --reference: mesh, or com (the seed's published S_G)")
      ->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();
  const auto add_scene_options = [](CLI::App* cmd, io::RunConfig& c) {
    return std::array<CLI::Option*, 3>{
        cmd->add_option("--finder-box", c.finder_box, "contact-point-finder box: seed (the seed's, protocol 4.2) or object")
            ->check(CLI::IsMember({"seed", "object"}))->capture_default_str(),
        cmd->add_option("--contact-normals", c.contact_normals, "S_c normals: seed (nearest collision triangle) or surface")
            ->check(CLI::IsMember({"seed", "surface"}))->capture_default_str(),
        cmd->add_option("--contact-points", c.contact_points, "the seed's S_c and box: a seed-oracle --dump-scene JSON")
            ->check(CLI::ExistingFile)};
  };
  const auto o_scene = add_scene_options(run_cmd, rc);
  auto* o_seed_loop = run_cmd->add_flag("--seed-random-baseline", rc.search.seed_random_baseline,
                                       "random baselines as the seed looped (generation 1 repeated, invalids replaced by duplicates)");
  std::string physics_preset = "default";
  auto* o_physics = run_cmd->add_option("--physics", physics_preset, "physics preset: default (the paper's protocol) or fast (docs/evaluator.md)")
      ->check(CLI::IsMember(eval::physics_preset_names()))->capture_default_str();
  auto* o_engine = run_cmd->add_option("--engine", rc.engine, "physics engine: bullet (the paper's), mujoco, or both (Bullet steers, MuJoCo cross-checks each success; docs/evaluator.md)")
      ->check(CLI::IsMember(eval::engine_names()))->capture_default_str();
  auto* o_record = run_cmd->add_flag("--evaluations", rc.record_evaluations,
                                     "also write evaluations.csv: every evaluation, valid or not (qdgrasp_bench_eval --from-run)");

  DatasetOptions dso;
  std::string dataset_config;
  CLI::App* ds_cmd = app.add_subcommand("dataset", "objects x hands x methods x seeds as one dataset folder: in shards "
                                                   "(Slurm arrays), resumable, merged per object and hand");
  ds_cmd->add_option("--out", dso.out, "dataset folder")->required();
  std::vector<CLI::Option*> plan_options = {
      ds_cmd->add_option("--objects", dso.objects, "objects: folders (their object URDFs, else meshes), list files "
                                                   "(.txt), builtin:*, or specs as run --object takes them"),
      ds_cmd->add_option("--hands", dso.hands, "hands (as run --hand)")->capture_default_str(),
      ds_cmd->add_option("--methods", dso.methods, "methods (qdgrasp list)")->capture_default_str(),
      ds_cmd->add_option("--seeds", dso.seeds, "seeds")->capture_default_str(),
      ds_cmd->add_option("--config", dataset_config, "the run configuration every job shares (YAML, as run --config)")
          ->check(CLI::ExistingFile),
      ds_cmd->add_option("--budget", dso.base.search.budget, "valid evaluations per job")->check(CLI::PositiveNumber),
      ds_cmd->add_option("--batch", dso.base.search.batch_size,
                         "population / offspring size (default: each method's, 500 or 100 for *_explore)")
          ->check(CLI::PositiveNumber),
      ds_cmd->add_option("--assets", dso.base.assets, "assets folder; default $QDGRASP_ASSETS"),
      ds_cmd->add_option("--density", dso.base.object_density, "the bare meshes' density (kg/m^3; default 500, with a notice)"),
      ds_cmd->add_option("--scale", dso.base.object_scale, "the bare meshes' uniform scale (ACRONYM's per-object scale)")};
  std::string dataset_units;
  plan_options.push_back(ds_cmd->add_option("--units", dataset_units, "the bare meshes' length unit: mm, cm or m (sets --scale)")
                             ->check(CLI::IsMember({"mm", "cm", "m"}))->excludes(plan_options.back()));
  ds_cmd->add_option("--threads", dso.threads, "evaluation threads per job (0 = all cores; Slurm: --cpus-per-task)")
      ->capture_default_str();
  ds_cmd->add_option("--shard", dso.shard, "run the jobs of shard i of N (job k is in shard k mod N), e.g. "
                                           "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT")->capture_default_str();
  ds_cmd->add_flag("--resume", dso.resume, "continue the dataset of --out: skip complete jobs (checked), continue "
                                           "interrupted ones from their checkpoints");
  ds_cmd->add_flag("--plan-only", dso.plan_only, "write dataset.yaml (and index.csv) and run nothing: the step before "
                                                 "submitting array tasks");
  auto* o_ds_status = ds_cmd->add_flag("--status", dso.status, "print every job's state and write index.csv");
  auto* o_ds_merge = ds_cmd->add_flag("--merge", dso.merge, "build the merged view (grasps/, meshes/) from the complete jobs");
  o_ds_status->excludes(o_ds_merge);

  std::string cov_run, cov_reference, cov_frame = "mesh";
  CLI::App* cov_cmd = app.add_subcommand("coverage", "cvg(G) of a run against a reference set");
  cov_cmd->add_option("--run", cov_run, "run folder")->required()->check(CLI::ExistingDirectory);
  cov_cmd->add_option("--reference", cov_reference, "reference CSV")->required()->check(CLI::ExistingFile);
  cov_cmd->add_option("--reference-frame", cov_frame, "frame of the reference: mesh, or com (the seed's published S_G)")
      ->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();

  std::string ref_out, ref_frame = "mesh";
  std::vector<std::string> ref_runs;
  CLI::App* ref_cmd = app.add_subcommand("reference", "merge runs into a reference set S_G");
  ref_cmd->add_option("--out", ref_out, "reference CSV to write")->required();
  ref_cmd->add_option("--frame", ref_frame, "frame of the positions written: mesh or com")
      ->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();
  ref_cmd->add_option("runs", ref_runs, "run folders")->required()->check(CLI::ExistingDirectory);

  EvaluateOptions eo;
  CLI::App* eval_cmd = app.add_subcommand("evaluate", "simulate one grasp and print its outcome");
  eval_cmd->add_option("--hand", eo.hand, "hand")->capture_default_str();
  eval_cmd->add_option("--object", eo.object, "object")->capture_default_str();
  eval_cmd->add_option("--mass", eo.scene.object_mass, "a bare mesh object's mass (kg)");
  eval_cmd->add_option("--scale", eo.scene.object_scale, "a bare mesh object's uniform scale");
  eval_cmd->add_option("--density", eo.scene.object_density, "a bare mesh object's density (kg/m^3) without --mass");
  std::string eval_units;
  auto* o_eval_units = eval_cmd->add_option("--units", eval_units, "a bare mesh's length unit: mm, cm or m (sets --scale)")
      ->check(CLI::IsMember({"mm", "cm", "m"}));
  eval_cmd->add_option("--assets", eo.assets, "assets folder; default $QDGRASP_ASSETS")->capture_default_str();
  auto* o_pose = eval_cmd->add_option("--pose", eo.pose, "x y z qx qy qz qw of the hand base")->expected(7);
  auto* o_poses = eval_cmd->add_option("--poses", eo.poses, "batch: a CSV of poses (id, x..qw, synergy, <joint>_init)")
      ->check(CLI::ExistingFile);
  auto* o_genomes = eval_cmd->add_option("--genomes", eo.genomes, "batch: a CSV of genomes (id, g0..), mapped by --method's prior")
      ->check(CLI::ExistingFile);
  o_pose->excludes(o_poses)->excludes(o_genomes);
  o_poses->excludes(o_genomes);
  eval_cmd->add_option("--out", eo.out, "batch: the outcome table to write (columns line up with the seed oracle's)");
  eval_cmd->add_option("--method", eo.method, "batch --genomes: the method whose prior maps them")->capture_default_str();
  eval_cmd->add_option("--threads", eo.threads, "batch: evaluation threads (0 = all cores)")->capture_default_str();
  eval_cmd->add_option("--seed", eo.seed, "seed of the drawn S_c and of domain randomisation")->capture_default_str();
  add_scene_options(eval_cmd, eo.scene);
  eval_cmd->add_option("--frame", eo.frame, "frame of --pose")->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();
  eval_cmd->add_option("--synergy", eo.synergy, "synergy index")->capture_default_str();
  eval_cmd->add_option("--init-joints", eo.init_joints, "start values of the gene joints (Barrett spread)");
  auto* o_eval_physics = eval_cmd->add_option("--physics", eo.physics, "physics preset: default (the paper's protocol) or fast")
      ->check(CLI::IsMember(eval::physics_preset_names()))->capture_default_str();
  eval_cmd->add_flag("--json", eo.json, "one JSON line");
  auto* o_eval_engine = eval_cmd->add_option("--engine", eo.engine, "physics engine: bullet, mujoco, or both (Bullet, successes cross-checked by MuJoCo)")
      ->check(CLI::IsMember(eval::engine_names()))->capture_default_str();
  eval_cmd->add_option("--write-mjcf", eo.write_mjcf, "--engine mujoco: also write the generated MJCF model (for MuJoCo's own tools)");
  eval_cmd->add_option("--config", eo.config, "take the protocol, engine and mujoco settings from this run configuration (YAML)")
      ->check(CLI::ExistingFile);
  eval_cmd->add_option("--trace", eo.trace, "single pose: write the state after every Bullet step to this CSV");

  std::string list_assets = pipeline::default_assets_dir();
  CLI::App* list_cmd = app.add_subcommand("list", "hands, objects and methods");
  list_cmd->add_option("--assets", list_assets, "assets folder; default $QDGRASP_ASSETS")->capture_default_str();

  std::string export_dir, export_format, export_out;
  CLI::App* export_cmd = app.add_subcommand("export", "a run's grasps in another format");
  export_cmd->add_option("--run", export_dir, "run folder")->required()->check(CLI::ExistingDirectory);
  export_cmd->add_option("--format", export_format, "acronym | csv | isaac_grasp | graspnet")
      ->required()->check(CLI::IsMember({"acronym", "csv", "isaac_grasp", "graspnet"}));
  export_cmd->add_option("--out", export_out, "output file (default: in the run folder)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run_cmd && o_resume->count()) {
      // The run's own config.yaml is its configuration; anything else would be another run.
      for (const CLI::Option* o : run_cmd->get_options()) {
        if (o != o_resume && o != o_threads && o != o_budget && o->get_name() != "--help" && o->count() > 0) {
          throw InvalidArgument("run --resume " + resume_dir + ": " + o->get_name() +
                                " cannot be changed when resuming (the run's config.yaml is its configuration); "
                                "only --threads and a larger --budget may be given");
        }
      }
      io::RunConfig resumed = io::load_run_config(fs::path(resume_dir) / "config.yaml");
      if (o_threads->count()) resumed.search.threads = rc.search.threads;
      if (o_budget->count()) resumed.search.budget = rc.search.budget;  // checked by run_search: only raised
      return run(resumed, resume_dir, RunOptions{.resume = true});
    }
    if (*run_cmd) {
      if (!config_file.empty()) {
        io::RunConfig file = io::load_run_config(config_file);
        // Flags given on the command line win over the file.
        if (o_hand->count()) file.hand = rc.hand;
        if (o_object->count()) file.object = rc.object;
        if (o_mass->count()) file.object_mass = rc.object_mass;
        if (o_scale->count()) file.object_scale = rc.object_scale;
        if (o_density->count()) file.object_density = rc.object_density;
        if (o_units->count()) file.object_scale = unit_scale(units);
        if (o_method->count()) file.search.method = pipeline::parse_method(method);
        if (o_budget->count()) file.search.budget = rc.search.budget;
        if (o_threads->count()) file.search.threads = rc.search.threads;
        if (o_seed->count()) file.search.seed = rc.search.seed;
        if (o_assets->count()) file.assets = rc.assets;
        if (o_dr->count()) file.physics.domain_randomisation.trials = rc.physics.domain_randomisation.trials;
        if (o_batch->count()) file.search.batch_size = rc.search.batch_size;
        if (o_reference->count()) file.reference = rc.reference;
        if (o_seed_loop->count()) file.search.seed_random_baseline = rc.search.seed_random_baseline;
        if (o_record->count()) file.record_evaluations = rc.record_evaluations;
        if (o_reference_frame->count()) file.reference_frame = rc.reference_frame;
        if (o_scene[0]->count()) file.finder_box = rc.finder_box;
        if (o_scene[1]->count()) file.contact_normals = rc.contact_normals;
        if (o_scene[2]->count()) file.contact_points = rc.contact_points;
        if (o_physics->count()) eval::apply_physics_preset(file.physics, physics_preset);
        if (o_engine->count()) file.engine = rc.engine;
        rc = file;
      } else {
        if (o_units->count()) rc.object_scale = unit_scale(units);
        rc.search.method = pipeline::parse_method(method);
        eval::apply_physics_preset(rc.physics, physics_preset);
      }
      return run(rc, out_dir);
    }
    if (*ds_cmd) {
      for (const CLI::Option* o : plan_options) dso.plan_given = dso.plan_given || o->count() > 0;
      QDGRASP_THROW_UNLESS(!dso.plan_given || !(dso.status || dso.merge),
                           "dataset --status / --merge read the plan of --out; they take no plan flags");
      if (dso.plan_given) {
        QDGRASP_THROW_UNLESS(!dso.objects.empty(), "dataset: --objects is required to plan a dataset");
        io::RunConfig base = dataset_config.empty() ? io::RunConfig{} : io::load_run_config(dataset_config);
        if (plan_options[5]->count()) base.search.budget = dso.base.search.budget;
        if (plan_options[6]->count()) base.search.batch_size = dso.base.search.batch_size;
        if (plan_options[7]->count()) base.assets = dso.base.assets;
        if (plan_options[8]->count()) base.object_density = dso.base.object_density;
        if (plan_options[9]->count()) base.object_scale = dso.base.object_scale;
        if (plan_options[10]->count()) base.object_scale = unit_scale(dataset_units);
        dso.base = base;
      }
      return dataset(dso);
    }
    if (*eval_cmd) {
      if (o_eval_units->count()) eo.scene.object_scale = unit_scale(eval_units);
      eo.engine_given = o_eval_engine->count() > 0;
      eo.physics_given = o_eval_physics->count() > 0;
      return evaluate(eo);
    }
    if (*list_cmd) return list(list_assets);
    if (*cov_cmd) return coverage(cov_run, cov_reference, cov_frame);
    if (*ref_cmd) return reference(ref_out, ref_runs, ref_frame);
    if (*export_cmd) return export_run(export_dir, export_format, export_out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qdgrasp: %s\n", e.what());
    return 2;
  }
  return 0;
}
