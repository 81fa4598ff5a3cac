// A dataset job's plan, folder, shards, states and merged view (include/qdgrasp/io/dataset.hpp).
#include "qdgrasp/io/dataset.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "qdgrasp/common/text_file.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/io/acronym.hpp"
#include "qdgrasp/io/atomic_write.hpp"
#include "qdgrasp/io/file_lock.hpp"

namespace qdgrasp::io {

namespace fs = std::filesystem;

namespace {

const std::set<std::string> kMeshExtensions = {".obj", ".stl", ".ply", ".dae", ".off", ".glb", ".gltf", ".fbx"};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

std::vector<std::string> files_under(const fs::path& dir, const std::function<bool(const fs::path&)>& keep) {
  std::vector<std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(dir, fs::directory_options::follow_directory_symlink)) {
    if (entry.is_regular_file() && keep(entry.path())) out.push_back(entry.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::size_t csv_rows(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::size_t lines = 0;
  std::string line;
  while (std::getline(in, line)) ++lines;
  return lines > 0 ? lines - 1 : 0;  // the header
}

}  // namespace

std::string object_name(const std::string& spec) {
  if (spec.rfind("builtin:", 0) == 0) return spec.substr(8);
  const fs::path p(spec);
  if (p.has_extension()) return p.stem().string();
  return p.filename().string();
}

namespace {

/// A path in a list or table, relative to the list's folder when it names a file there.
std::string relative_to(const std::string& list, const std::string& entry) {
  const fs::path p(entry);
  if (entry.rfind("builtin:", 0) != 0 && p.is_relative() && fs::exists(fs::path(list).parent_path() / p)) {
    return (fs::path(list).parent_path() / p).string();
  }
  return entry;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, cell.find_last_not_of(" \t\r") - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::vector<DatasetObject> read_object_table(const std::string& file) {
  std::ifstream in(file);
  QDGRASP_THROW_UNLESS(in.is_open(), "--objects '", file, "': cannot open the object table");
  std::string line;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) header = split_csv_line(line);
  }
  const auto column = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : int(it - header.begin());
  };
  const int c_object = column("object"), c_mass = column("mass"), c_density = column("density"),
            c_scale = column("scale"), c_units = column("units");
  QDGRASP_THROW_UNLESS(c_object >= 0, file, ": an object table needs a header with an 'object' column (and optionally ",
                       "mass, density, scale, units)");
  for (const auto& h : header) {
    QDGRASP_THROW_UNLESS(h == "object" || h == "mass" || h == "density" || h == "scale" || h == "units", file,
                         ": unknown column '", h, "' (object, mass, density, scale, units)");
  }
  QDGRASP_THROW_UNLESS(c_scale < 0 || c_units < 0, file, ": give 'scale' or 'units', not both");
  std::vector<DatasetObject> out;
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const auto cells = split_csv_line(line);
    QDGRASP_THROW_UNLESS(cells.size() == header.size(), file, ":", n, ": ", cells.size(), " cells, the header has ",
                         header.size());
    DatasetObject o;
    o.spec = relative_to(file, cells[std::size_t(c_object)]);
    QDGRASP_THROW_UNLESS(!o.spec.empty(), file, ":", n, ": column 'object' is empty");
    const auto number = [&](int c, const char* name) {
      if (c < 0 || cells[std::size_t(c)].empty()) return 0.0;
      const std::string& text = cells[std::size_t(c)];
      double v = 0.0;
      std::size_t used = 0;
      try {
        v = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      QDGRASP_THROW_UNLESS(used == text.size() && std::isfinite(v) && v > 0.0, file, ":", n, ": column '", name,
                           "': expected a number > 0, got '", text, "'");
      return v;
    };
    o.mass = number(c_mass, "mass");
    o.density = number(c_density, "density");
    o.scale = number(c_scale, "scale");
    if (c_units >= 0 && !cells[std::size_t(c_units)].empty()) {
      const std::string& u = cells[std::size_t(c_units)];
      QDGRASP_THROW_UNLESS(u == "mm" || u == "cm" || u == "m", file, ":", n, ": column 'units': mm, cm or m, got '", u, "'");
      o.scale = u == "mm" ? 0.001 : u == "cm" ? 0.01 : 1.0;
    }
    out.push_back(std::move(o));
  }
  QDGRASP_THROW_UNLESS(!out.empty(), "--objects '", file, "': an object table with no object in it");
  return out;
}

}  // namespace

std::vector<DatasetObject> expand_objects(const std::vector<std::string>& specs) {
  std::vector<DatasetObject> out;
  for (const auto& spec : specs) {
    if (fs::is_regular_file(spec) && lower(fs::path(spec).extension().string()) == ".csv") {
      const auto table = read_object_table(spec);
      out.insert(out.end(), table.begin(), table.end());
      continue;
    }
    std::vector<std::string> mine;
    if (spec == "builtin:*") {
      for (const auto& name : geometry::builtin_object_names()) mine.push_back("builtin:" + name);
    } else if (fs::is_directory(spec)) {
      mine = files_under(spec, [](const fs::path& p) { return lower(p.extension().string()) == ".urdf"; });
      if (mine.empty()) {
        mine = files_under(spec, [](const fs::path& p) { return kMeshExtensions.contains(lower(p.extension().string())); });
      }
      QDGRASP_THROW_UNLESS(!mine.empty(), "--objects '", spec, "': a folder with no object URDF and no mesh file (",
                           "looked for .urdf, then .obj, .stl, .ply, .dae, .off, .glb, .gltf, .fbx)");
    } else if (fs::is_regular_file(spec) && lower(fs::path(spec).extension().string()) == ".txt") {
      std::ifstream in(spec);
      std::string line;
      for (std::size_t n = 1; std::getline(in, line); ++n) {
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        const auto b = line.find_first_not_of(" \t\r");
        if (b == std::string::npos) continue;
        line = line.substr(b, line.find_last_not_of(" \t\r") - b + 1);
        mine.push_back(relative_to(spec, line));
      }
      QDGRASP_THROW_UNLESS(!mine.empty(), "--objects '", spec, "': a list file with no object in it");
    } else {
      mine.push_back(spec);
    }
    for (auto& m : mine) out.push_back({std::move(m)});
  }
  QDGRASP_THROW_UNLESS(!out.empty(), "--objects: no object given");
  std::map<std::string, std::string> by_name;
  for (const auto& o : out) {
    const auto [it, fresh] = by_name.emplace(object_name(o.spec), o.spec);
    QDGRASP_THROW_UNLESS(fresh, "--objects: '", it->second, "' and '", o.spec, "' share the name '", it->first,
                         "' (job and file names); rename one or list them in separate datasets");
  }
  return out;
}

DatasetPlan plan_dataset(const RunConfig& base, const std::vector<DatasetObject>& objects,
                         const std::vector<std::string>& hands, const std::vector<std::string>& methods,
                         const std::vector<std::uint64_t>& seeds) {
  QDGRASP_THROW_UNLESS(!hands.empty(), "--hands: no hand given");
  QDGRASP_THROW_UNLESS(!methods.empty(), "--methods: no method given");
  QDGRASP_THROW_UNLESS(!seeds.empty(), "--seeds: no seed given");
  for (const auto& m : methods) (void)pipeline::parse_method(m);
  RunConfig shared = base;
  shared.search.threads = 0;
  DatasetPlan plan;
  plan.config_text = run_config_yaml(shared);
  std::set<std::string> names;
  for (const auto& object : objects) {
    for (const auto& hand : hands) {
      for (const auto& method : methods) {
        for (const auto seed : seeds) {
          DatasetJob job;
          job.index = plan.jobs.size();
          job.object = object.spec;
          job.object_name = object_name(object.spec);
          job.mass = object.mass;
          job.density = object.density;
          job.scale = object.scale;
          job.hand = hand;
          job.method = method;
          job.seed = seed;
          job.name = job.object_name + "__" + object_name(hand) + "__" + method + "__seed" + std::to_string(seed);
          QDGRASP_THROW_UNLESS(names.insert(job.name).second, "dataset: two jobs named '", job.name,
                               "' (a hand or seed listed twice?)");
          plan.jobs.push_back(std::move(job));
        }
      }
    }
  }
  return plan;
}

std::string dataset_yaml(const DatasetPlan& plan) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "qdgrasp-dataset";
  out << YAML::Key << "format_version" << YAML::Value << 1;
  out << YAML::Key << "config" << YAML::Value << YAML::Literal << plan.config_text;
  out << YAML::Key << "jobs" << YAML::Value << YAML::BeginSeq;
  for (const auto& j : plan.jobs) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << j.name;
    out << YAML::Key << "object" << YAML::Value << j.object;
    out << YAML::Key << "hand" << YAML::Value << j.hand;
    out << YAML::Key << "method" << YAML::Value << j.method;
    out << YAML::Key << "seed" << YAML::Value << j.seed;
    // An object table's values; absent = the shared configuration's.
    if (j.mass > 0.0) out << YAML::Key << "mass" << YAML::Value << j.mass;
    if (j.density > 0.0) out << YAML::Key << "density" << YAML::Value << j.density;
    if (j.scale > 0.0) out << YAML::Key << "scale" << YAML::Value << j.scale;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

DatasetPlan load_dataset_plan(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InvalidArgument(file.string() + ": " + e.what());
  }
  const std::string name = file.string();
  QDGRASP_THROW_UNLESS(root.IsMap() && root["format"] && root["format"].as<std::string>("") == "qdgrasp-dataset",
                       name, ": not a qdgrasp dataset plan (no 'format: qdgrasp-dataset')");
  QDGRASP_THROW_UNLESS(root["format_version"] && root["format_version"].as<int>(0) == 1, name,
                       ": field 'format_version': this qdgrasp reads version 1");
  QDGRASP_THROW_UNLESS(root["config"] && root["config"].IsScalar(), name, ": field 'config': missing or not text");
  QDGRASP_THROW_UNLESS(root["jobs"] && root["jobs"].IsSequence(), name, ": field 'jobs': missing or not a list");
  DatasetPlan plan;
  plan.config_text = root["config"].as<std::string>();
  (void)parse_run_config(plan.config_text, name + ", field 'config'");
  try {
    for (const auto& j : root["jobs"]) {
      DatasetJob job;
      job.index = plan.jobs.size();
      job.name = j["name"].as<std::string>();
      job.object = j["object"].as<std::string>();
      job.object_name = object_name(job.object);
      job.hand = j["hand"].as<std::string>();
      job.method = j["method"].as<std::string>();
      job.seed = j["seed"].as<std::uint64_t>();
      job.mass = j["mass"] ? j["mass"].as<double>() : 0.0;
      job.density = j["density"] ? j["density"].as<double>() : 0.0;
      job.scale = j["scale"] ? j["scale"].as<double>() : 0.0;
      plan.jobs.push_back(std::move(job));
    }
  } catch (const YAML::Exception& e) {
    throw InvalidArgument(name + ": field 'jobs', entry " + std::to_string(plan.jobs.size()) + ": " + e.what());
  }
  return plan;
}

DatasetPlan create_or_check_plan(const fs::path& dir, const DatasetPlan& plan) {
  fs::create_directories(dir / "runs");
  const fs::path file = dir / "dataset.yaml";
  const std::string text = dataset_yaml(plan);
  // Of several processes creating the plan at once, one writes it; the others compare.
  if (!fs::exists(file) && write_file_atomically(file, text, /*replace=*/false)) return plan;
  DatasetPlan existing = load_dataset_plan(file);
  if (dataset_yaml(existing) == text) return existing;
  std::string why = "its shared configuration differs";
  if (existing.jobs.size() != plan.jobs.size()) {
    why = "it plans " + std::to_string(existing.jobs.size()) + " jobs, these flags " + std::to_string(plan.jobs.size());
  } else {
    for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
      if (existing.jobs[k].name != plan.jobs[k].name || existing.jobs[k].object != plan.jobs[k].object) {
        why = "job " + std::to_string(k) + " is '" + existing.jobs[k].name + "' there, '" + plan.jobs[k].name + "' here";
        break;
      }
    }
  }
  throw InvalidArgument(file.string() + ": the folder holds another dataset (" + why +
                        "); give its flags again, or only --out to continue it, or another --out");
}

RunConfig job_config(const DatasetPlan& plan, const DatasetJob& job) {
  RunConfig c = parse_run_config(plan.config_text, "dataset.yaml, field 'config'");
  c.hand = job.hand;
  c.object = job.object;
  c.search.method = pipeline::parse_method(job.method);
  c.search.seed = job.seed;
  if (job.mass > 0.0) c.object_mass = job.mass;
  if (job.density > 0.0) c.object_density = job.density;
  if (job.scale > 0.0) c.object_scale = job.scale;
  return c;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  try {
    QDGRASP_THROW_UNLESS(slash != std::string::npos, "");
    std::size_t used = 0;
    s.index = std::stoul(text.substr(0, slash), &used);
    QDGRASP_THROW_UNLESS(used == slash, "");
    s.count = std::stoul(text.substr(slash + 1), &used);
    QDGRASP_THROW_UNLESS(used == text.size() - slash - 1, "");
  } catch (const std::exception&) {
    throw InvalidArgument("--shard '" + text + "': expected i/N, e.g. 0/4 (Slurm: $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)");
  }
  QDGRASP_THROW_UNLESS(s.count > 0 && s.index < s.count, "--shard '", text, "': need 0 <= i < N");
  return s;
}

const char* to_string(JobStatus status) {
  switch (status) {
    case JobStatus::Pending: return "pending";
    case JobStatus::Running: return "running";
    case JobStatus::Incomplete: return "incomplete";
    case JobStatus::Done: return "done";
    case JobStatus::Failed: return "failed";
  }
  return "?";
}

fs::path job_dir(const fs::path& dataset_dir, const DatasetJob& job) { return dataset_dir / "runs" / job.name; }

fs::path job_lock_file(const fs::path& dataset_dir, const DatasetJob& job) {
  return dataset_dir / "runs" / (job.name + ".lock");
}

JobState job_state(const fs::path& dataset_dir, const DatasetJob& job, bool locked_here) {
  JobState s;
  const fs::path dir = job_dir(dataset_dir, job);
  if (!locked_here && !FileLock(job_lock_file(dataset_dir, job), /*create=*/false).held()) {
    s.status = JobStatus::Running;
    return s;
  }
  if (fs::exists(dir / "error.txt")) {
    s.status = JobStatus::Failed;
    std::ifstream in(dir / "error.txt");
    std::getline(in, s.message);
    return s;
  }
  if (!fs::exists(dir / "summary.json")) {
    s.status = fs::exists(dir / "checkpoint.bin") ? JobStatus::Incomplete : JobStatus::Pending;
    if (s.status == JobStatus::Incomplete) s.message = "interrupted: continues from its checkpoint";
    return s;
  }
  s.status = JobStatus::Incomplete;
  try {
    // JSON is YAML: yaml-cpp reads it, no second parser needed here.
    const YAML::Node summary = YAML::LoadFile((dir / "summary.json").string());
    const auto field = [&](const char* key) {
      QDGRASP_THROW_UNLESS(summary[key], "no field '", key, "'");
      return summary[key];
    };
    s.grasps = field("dataset_size").as<std::size_t>();
    s.successes = field("successes").as<std::size_t>();
    s.robust = field("robust").as<std::size_t>();
    s.evaluations = field("evaluations").as<std::size_t>();
    s.wall_seconds = field("wall_seconds").as<double>();
    if (field("interrupted").as<bool>()) {
      s.message = "interrupted (Ctrl-C or SIGTERM): continues from its checkpoint";
      return s;
    }
  } catch (const std::exception& e) {
    s.message = std::string("summary.json unreadable: ") + e.what();
    return s;
  }
  // Verified, not trusted: the files hold what the summary counts.
  const std::size_t rows = csv_rows(dir / "grasps.csv");
  if (rows != s.grasps) {
    s.message = "grasps.csv has " + std::to_string(rows) + " grasps, summary.json " + std::to_string(s.grasps);
    return s;
  }
  try {
    const std::size_t h5 = acronym_grasp_count(dir / "grasps.h5");
    if (h5 != s.grasps) {
      s.message = "grasps.h5 has " + std::to_string(h5) + " grasps, summary.json " + std::to_string(s.grasps);
      return s;
    }
  } catch (const Error& e) {
    s.message = e.what();
    return s;
  }
  s.status = JobStatus::Done;
  return s;
}

void write_index(const fs::path& dataset_dir, const DatasetPlan& plan, const std::vector<JobState>& states) {
  std::ostringstream out;
  out.precision(6);
  out << "job,name,object,hand,method,seed,status,grasps,successes,robust,evaluations,wall_seconds,file,message\n";
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    const auto& j = plan.jobs[k];
    const auto& s = states.at(k);
    std::string message = s.message;
    std::replace(message.begin(), message.end(), '"', '\'');
    out << j.index << ',' << j.name << ',' << j.object << ',' << j.hand << ',' << j.method << ',' << j.seed << ','
        << to_string(s.status) << ',' << s.grasps << ',' << s.successes << ',' << s.robust << ',' << s.evaluations
        << ',' << s.wall_seconds << ',' << (s.status == JobStatus::Done ? "runs/" + j.name + "/grasps.h5" : "") << ",\""
        << message << "\"\n";
  }
  write_file_atomically(dataset_dir / "index.csv", out.str());
}

std::vector<MergedFile> merge_dataset(const fs::path& dataset_dir, const DatasetPlan& plan,
                                      const std::vector<JobState>& states) {
  // Pairs in the order their first job comes.
  std::vector<std::pair<std::string, std::string>> pairs;
  std::map<std::pair<std::string, std::string>, std::vector<std::size_t>> jobs_of;
  for (const auto& j : plan.jobs) {
    const auto key = std::make_pair(j.object_name, object_name(j.hand));
    if (!jobs_of.contains(key)) pairs.push_back(key);
    jobs_of[key].push_back(j.index);
  }
  fs::create_directories(dataset_dir / "grasps");
  fs::create_directories(dataset_dir / "meshes");
  std::vector<MergedFile> merged;
  for (const auto& key : pairs) {
    MergedFile m;
    m.object_name = key.first;
    m.hand = key.second;
    m.file = "grasps/" + key.first + "__" + key.second + ".h5";
    m.jobs_planned = jobs_of[key].size();
    std::vector<fs::path> inputs;
    std::vector<std::string> names;
    for (const std::size_t k : jobs_of[key]) {
      if (states.at(k).status != JobStatus::Done) continue;
      inputs.push_back(job_dir(dataset_dir, plan.jobs[k]) / "grasps.h5");
      names.push_back(plan.jobs[k].name);
      m.grasps += states[k].grasps;
    }
    m.jobs = inputs.size();
    if (inputs.empty()) {
      fs::remove(dataset_dir / m.file);
      continue;
    }
    // The run's mesh (meshes/<model name>.obj in its folder) as meshes/<object>.obj of the dataset.
    const std::string mesh = "meshes/" + key.first + ".obj";
    const fs::path run_meshes = inputs.front().parent_path() / "meshes";
    for (const auto& entry : fs::directory_iterator(run_meshes)) {
      if (entry.path().extension() == ".obj") {
        write_file_atomically(dataset_dir / mesh, read_text_file(entry.path()));
        break;
      }
    }
    merge_acronym(dataset_dir / m.file, inputs, names, mesh);
    merged.push_back(m);
  }
  return merged;
}

}  // namespace qdgrasp::io
