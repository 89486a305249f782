// Trajectories, the simulator (a scenario file, or a configuration built in Python), its time series as numpy
// columns and its summary as a dict, and run folders read back.
#include <memory>

#include "common.hpp"
#include "riskspace/human.hpp"
#include "riskspace/run_export.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/simulator.hpp"
#include "riskspace/trajectory.hpp"

namespace riskspace::python {
namespace {

// Collects every sample (at the log rate) and the pairs in memory. No Python calls: runs without the GIL.
struct Collector : SimulationObserver {
  std::vector<std::string> columns;  // the numeric ones, in the file's order
  std::vector<std::vector<double>> values;
  std::vector<std::string> status, region;
  std::vector<PairSample> pairs;
  std::vector<double> row;
  std::vector<std::string> pair_names;
  std::string error;
  size_t bodies = 0;
  int dof = 0;

  void onStart(const SimulationConfig& config, const RiskSpace& space) override {
    std::vector<std::string> names;
    for (const auto& b : config.scene.bodies) names.push_back(b.name);
    const std::vector<std::string> all = timeSeriesColumns(config.model.dofNames(), names);
    for (const auto& c : all)
      if (!isWordColumn(c)) columns.push_back(c);
    values.assign(columns.size(), {});
    bodies = config.scene.bodies.size();
    dof = config.model.dof();
    for (const auto& p : space.pairs()) pair_names.push_back(p.name);
  }
  void onSample(const Sample& s) override {
    status.emplace_back(controlStatusName(s.status));
    region.emplace_back(regionName(s.region));
    row.clear();
    timeSeriesNumbers(s, row);
    if (row.size() != values.size()) {
      error = "a sample with " + std::to_string(row.size()) + " numbers for " + std::to_string(values.size()) + " columns";
      return;
    }
    for (size_t c = 0; c < row.size(); ++c) values[c].push_back(row[c]);
  }
  void onPairs(const std::vector<PairSample>& p) override { pairs.insert(pairs.end(), p.begin(), p.end()); }
};

py::dict summaryDict(const SimulationSummary& s) {
  return py::module_::import("json").attr("loads")(summaryJson(s));
}

py::dict seriesDict(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& values,
                    const std::vector<std::string>& status, const std::vector<std::string>& region) {
  py::dict out;
  for (size_t i = 0; i < columns.size(); ++i) {
    if (i == 1) {
      out["status"] = status;
      out["region"] = region;
    }
    out[py::str(columns[i])] = py::array_t<double>(static_cast<py::ssize_t>(values[i].size()), values[i].data());
  }
  return out;
}

py::dict pairsDict(const std::vector<PairSample>& pairs) {
  const auto n = static_cast<py::ssize_t>(pairs.size());
  py::array_t<double> t(n), r(n), d(n), a({n, py::ssize_t(3)}), b({n, py::ssize_t(3)});
  py::array_t<int> k(n);
  auto tt = t.mutable_unchecked<1>(), rr = r.mutable_unchecked<1>(), dd = d.mutable_unchecked<1>();
  auto aa = a.mutable_unchecked<2>(), bb = b.mutable_unchecked<2>();
  auto kk = k.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const PairSample& p = pairs[static_cast<size_t>(i)];
    tt(i) = p.t, kk(i) = p.pair, rr(i) = p.r_plus, dd(i) = p.distance;
    for (int j = 0; j < 3; ++j) aa(i, j) = p.point_a[j], bb(i, j) = p.point_b[j];
  }
  py::dict out;
  out["t"] = t, out["pair"] = k, out["r_plus"] = r, out["distance"] = d, out["point_a"] = a, out["point_b"] = b;
  return out;
}

ScenarioOverrides overridesFrom(const py::object& o) {
  ScenarioOverrides out;
  if (o.is_none()) return out;
  if (py::isinstance<py::dict>(o)) {
    for (const auto& kv : o.cast<py::dict>()) {
      const py::object v = py::reinterpret_borrow<py::object>(kv.second);
      out.emplace_back(py::str(kv.first).cast<std::string>(),
                       py::isinstance<py::str>(v) ? v.cast<std::string>() : py::str(py::module_::import("json").attr("dumps")(v)).cast<std::string>());
    }
    return out;
  }
  for (const auto& item : o) {
    const std::string s = py::str(item).cast<std::string>();
    const auto eq = s.find('=');
    if (eq == std::string::npos) fail("overrides", s, "expected key=value");
    out.emplace_back(s.substr(0, eq), s.substr(eq + 1));
  }
  return out;
}

struct SimulationResult {
  py::dict summary, series, pairs_dict;
  bool has_pairs = false;
  std::vector<std::string> numeric_columns, pair_names;
  std::vector<std::vector<double>> values;
};

SimulationResult run(const SimulationConfig& config) {
  Collector collector;
  SimulationSummary summary;
  {
    py::gil_scoped_release release;
    summary = simulate(config, &collector);
  }
  if (!collector.error.empty()) throw Error(collector.error);
  SimulationResult out;
  out.summary = summaryDict(summary);
  out.series = seriesDict(collector.columns, collector.values, collector.status, collector.region);
  out.has_pairs = config.record_pairs;
  if (config.record_pairs) out.pairs_dict = pairsDict(collector.pairs);
  out.numeric_columns = collector.columns;
  out.pair_names = collector.pair_names;
  out.values = std::move(collector.values);
  return out;
}

Trajectory makeTrajectory(const Eigen::MatrixXd& points, const std::vector<double>& times, TrajectoryBlend blend) {
  std::vector<Eigen::VectorXd> p;
  for (Eigen::Index i = 0; i < points.rows(); ++i) p.emplace_back(points.row(i).transpose());
  if (!points.allFinite()) fail("points", "non-finite", "waypoints must be finite");
  return Trajectory(std::move(p), times, blend);
}

}  // namespace

void bindSimulator(py::module_& m) {
  bindEnum<TrajectoryBlend>(m, "TrajectoryBlend", "rest_to_rest, spline, periodic_spline.");
  py::class_<Trajectory>(m, "Trajectory", "A waypoint path with continuous velocity and acceleration: points (N, d), times (N,) [s] (periodic_spline: N + 1).")
      .def(py::init(&makeTrajectory), py::arg("points"), py::arg("times"), py::arg("blend") = TrajectoryBlend::Spline)
      .def_static("timed", [](const Eigen::MatrixXd& points, double v, double a, TrajectoryBlend blend, double start) {
        std::vector<Eigen::VectorXd> p;
        for (Eigen::Index i = 0; i < points.rows(); ++i) p.emplace_back(points.row(i).transpose());
        return Trajectory::timed(std::move(p), v, a, blend, start);
      }, py::arg("points"), py::arg("max_velocity"), py::arg("max_acceleration"), py::arg("blend") = TrajectoryBlend::RestToRest, py::arg("start") = 0.0)
      .def_property_readonly("dimension", &Trajectory::dimension)
      .def_property_readonly("start_time", &Trajectory::startTime)
      .def_property_readonly("end_time", &Trajectory::endTime)
      .def_property_readonly("times", &Trajectory::times)
      .def("sample", [](const Trajectory& tr, double t) {
        Eigen::VectorXd p(tr.dimension()), v(tr.dimension()), a(tr.dimension());
        tr.sample(t, p, v, a);
        return py::make_tuple(p, v, a);
      }, py::arg("t"), "(position, velocity, acceleration) at t [s], each (d,).");

  bindEnum<PlantKind>(m, "PlantKind", "kinematic or mujoco.");
  py::class_<Rates>(m, "Rates", "[Hz] control, command, sensing, log.")
      .def(py::init<>())
      .def_readwrite("control", &Rates::control)
      .def_readwrite("command", &Rates::command)
      .def_readwrite("sensing", &Rates::sensing)
      .def_readwrite("log", &Rates::log);
  py::class_<BodyScript>(m, "BodyScript", "How an environment body moves: a path of its origin (Trajectory of dimension 3), appear_at, disappear_at [s].")
      .def(py::init([](std::optional<Trajectory> path, double appear, double disappear) {
        if (path && path->dimension() != 3) fail("path", std::to_string(path->dimension()), "a body's path has dimension 3");
        BodyScript s;
        s.path = std::move(path);
        s.appear_at = appear;
        s.disappear_at = disappear;
        return s;
      }), py::arg("path") = py::none(), py::arg("appear_at") = -std::numeric_limits<double>::infinity(),
           py::arg("disappear_at") = std::numeric_limits<double>::infinity())
      .def_readonly("path", &BodyScript::path)
      .def_readonly("appear_at", &BodyScript::appear_at)
      .def_readonly("disappear_at", &BodyScript::disappear_at)
      .def_readonly("human", &BodyScript::human);
  py::class_<NominalTask, NominalTaskParams>(m, "NominalTask", "The nominal task and its references over time.")
      .def(py::init<>())
      .def_readwrite("joint_path", &NominalTask::joint_path)
      .def_readwrite("joint_setpoint", &NominalTask::joint_setpoint)
      .def_readwrite("cartesian_path", &NominalTask::cartesian_path);
  py::class_<MetricsWindow>(m, "MetricsWindow", "[from, to] [s]: the part of a run the summary measures.")
      .def(py::init<>())
      .def_readwrite("from_", &MetricsWindow::from)
      .def_readwrite("to", &MetricsWindow::to);

  py::class_<SimulationConfig>(m, "SimulationConfig",
                               "A whole simulation: load_scenario() gives one; or build one: SimulationConfig(model), "
                               "add_body(), then set q0, duration, avoidance, ...")
      .def(py::init([](const Model& model) {
        SimulationConfig c;
        c.name = "python";
        c.source = "python";
        c.model = model;
        c.q0 = model.home();
        c.qd0 = Eigen::VectorXd::Zero(model.dof());
        return c;
      }), py::arg("model"))
      .def_readwrite("name", &SimulationConfig::name)
      .def_readwrite("source", &SimulationConfig::source)
      .def_property("model", [](const SimulationConfig& c) { return std::make_shared<Model>(c.model); },
                    [](SimulationConfig& c, const Model& model) { c.model = model; })
      .def_property_readonly("scene", [](const SimulationConfig& c) { return c.scene; })
      .def_property_readonly("scripts", [](const SimulationConfig& c) { return c.scripts; })
      .def("add_body", [](SimulationConfig& c, const EnvironmentBody& body, const BodyScript& script) {
        if (c.scene.bodyIndex(body.name) >= 0) fail("body", body.name, "the scene has a body of this name already");
        c.scene.bodies.push_back(body);
        c.scripts.push_back(script);
        return static_cast<int>(c.scene.bodies.size()) - 1;
      }, py::arg("body"), py::arg("script") = BodyScript{}, "Adds an environment body and its script; returns its index.")
      .def_readwrite("risk", &SimulationConfig::risk)
      .def_readwrite("avoidance", &SimulationConfig::avoidance)
      .def_readwrite("vic", &SimulationConfig::vic)
      .def_readwrite("transpose_jacobian", &SimulationConfig::transpose_jacobian)
      .def_readwrite("velocity_level", &SimulationConfig::velocity_level)
      .def_readwrite("nominal", &SimulationConfig::nominal)
      .def_readwrite("q0", &SimulationConfig::q0, "(n,) [rad, m]")
      .def_readwrite("qd0", &SimulationConfig::qd0, "(n,) [rad/s, m/s]")
      .def_readwrite("duration", &SimulationConfig::duration, "[s]")
      .def_readwrite("rates", &SimulationConfig::rates)
      .def_readwrite("plant", &SimulationConfig::plant)
      .def_readwrite("torque_gain", &SimulationConfig::torque_gain)
      .def_readwrite("velocity_gain", &SimulationConfig::velocity_gain)
      .def_readwrite("saturate", &SimulationConfig::saturate)
      .def_readwrite("saturation", &SimulationConfig::saturation)
      .def_readwrite("record_pairs", &SimulationConfig::record_pairs)
      .def_readwrite("metrics", &SimulationConfig::metrics)
      .def_property_readonly("warnings", [](const SimulationConfig& c) {
        std::vector<std::string> w;
        for (const auto& e : c.warnings) w.emplace_back(e.what());
        return w;
      })
      .def("add_person", [](SimulationConfig& c, const std::string& name, const std::shared_ptr<HumanTrack>& track) {
        HumanBodies person = addPersonToScene(c.scene, name, track);
        for (size_t i = 0; i < person.bodies.size(); ++i) {
          BodyScript s;
          s.human = static_cast<int>(c.humans.size());
          c.scripts.push_back(s);
        }
        c.humans.push_back(person);
        return person;
      }, py::arg("name"), py::arg("track"), "Adds a recorded person (HumanTrack): one capsule body per segment, moved by the track.")
      .def_property_readonly("num_people", [](const SimulationConfig& c) { return c.humans.size(); });

  py::class_<SimulationResult>(m, "SimulationResult",
                               "A run: summary (dict, as summary.json), series (dict of columns as timeseries.csv: "
                               "numpy arrays, status and region as lists of str), pairs (dict: t, pair, r_plus, "
                               "distance (k,), point_a, point_b (k, 3)) or None, pair_names.")
      .def_readonly("summary", &SimulationResult::summary)
      .def_readonly("series", &SimulationResult::series)
      .def_property_readonly("pairs", [](const SimulationResult& r) -> py::object {
        if (!r.has_pairs) return py::none();
        return r.pairs_dict;
      })
      .def_readonly("pair_names", &SimulationResult::pair_names)
      .def_readonly("columns", &SimulationResult::numeric_columns, "The numeric columns, in the file's order.")
      .def("array", [](const SimulationResult& r) {
        const size_t rows = r.values.empty() ? 0 : r.values[0].size();
        Eigen::MatrixXd out(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(r.values.size()));
        for (size_t c = 0; c < r.values.size(); ++c)
          for (size_t i = 0; i < rows; ++i) out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = r.values[c][i];
        return out;
      }, "(rows, columns) float64: every numeric column (see columns).");

  m.def("load_scenario", [](const std::string& path, const py::object& overrides) { return loadScenario(path, overridesFrom(overrides)); },
        py::arg("path"), py::arg("overrides") = py::none(),
        "Loads a scenario file (docs/scenarios.md); overrides: {'controller.sigma_threshold': 0.001} or ['key=value', ...]. "
        "InputError naming the file, line and field.");
  m.def("load_scenario_string", [](const std::string& yaml, const std::string& source, const std::string& base_dir, const py::object& overrides) {
    return loadScenarioString(yaml, source, base_dir, overridesFrom(overrides));
  }, py::arg("yaml"), py::arg("source") = "python", py::arg("base_dir") = ".", py::arg("overrides") = py::none());
  m.def("simulate", &run, py::arg("config"),
        "Runs a simulation to its end (the GIL is released meanwhile) and returns a SimulationResult.");
  m.def("run_scenario", [](const std::string& path, const py::object& overrides) { return run(loadScenario(path, overridesFrom(overrides))); },
        py::arg("path"), py::arg("overrides") = py::none(), "load_scenario() then simulate().");

  m.def("read_run_folder", [](const std::string& dir) {
    const RunFolder f = readRunFolder(dir);
    py::dict out;
    out["dir"] = f.dir;
    out["summary"] = summaryDict(f.summary);
    out["scenario_yaml"] = f.scenario_yaml;
    std::vector<std::string> numeric, status, region;
    std::vector<std::vector<double>> values;
    for (const auto& c : f.series.columns())
      if (!isWordColumn(c)) numeric.push_back(c), values.push_back(f.series[c]);
    for (auto s : f.series.status()) status.emplace_back(controlStatusName(s));
    for (auto r : f.series.region()) region.emplace_back(regionName(r));
    out["series"] = seriesDict(numeric, values, status, region);
    py::dict run;
    const RunInfo& r = f.run;
    run["scenario"] = r.scenario, run["source"] = r.source, run["robot"] = r.robot, run["robot_source"] = r.robot_source;
    run["dof_names"] = r.dof_names, run["plant"] = r.plant, run["controller"] = r.controller, run["duration_s"] = r.duration_s;
    run["cartesian_buffer_m"] = r.cartesian_buffer_m, run["joint_buffer_rad"] = r.joint_buffer_rad, run["sigma_threshold"] = r.sigma_threshold;
    py::dict rates;
    rates["control"] = r.rates.control, rates["command"] = r.rates.command, rates["sensing"] = r.rates.sensing, rates["log"] = r.rates.log;
    run["rates"] = rates;
    py::list pairs, env;
    for (const auto& p : r.pairs) pairs.append(py::dict(py::arg("name") = p.name, py::arg("kind") = p.kind, py::arg("buffer") = p.buffer));
    for (const auto& b : r.environment) env.append(py::dict(py::arg("name") = b.name, py::arg("kind") = b.kind, py::arg("fixed") = b.fixed));
    run["pairs"] = pairs, run["environment"] = env, run["warnings"] = r.warnings;
    out["run"] = run;
    out["pairs"] = f.pairs ? py::object(pairsDict(*f.pairs)) : py::object(py::none());
    return out;
  }, py::arg("dir"),
        "A run folder of `riskspace run` read back: {'summary': dict, 'series': dict of columns, 'run': dict (run.json), "
        "'pairs': dict or None, 'scenario_yaml': str, 'dir': str}. InputError for a missing or damaged file.");

  m.def("export_mcap", [](const std::string& dir, const std::string& file, double scene_rate) {
    McapExportResult r;
    McapExportOptions o;
    o.scene_rate_hz = scene_rate;
    {
      py::gil_scoped_release release;
      r = exportRunToMcap(dir, file, o);
    }
    py::dict out;
    out["rows"] = r.rows, out["scene_rows"] = r.scene_rows, out["messages"] = r.messages, out["chunks"] = r.chunks, out["bytes"] = r.bytes;
    py::dict topics;
    for (const auto& [topic, n] : r.per_topic) topics[py::str(topic)] = py::dict(py::arg("schema") = r.schema_of.at(topic), py::arg("messages") = n);
    out["topics"] = topics;
    return out;
  }, py::arg("dir"), py::arg("file"), py::arg("scene_rate") = McapExportOptions{}.scene_rate_hz,
        "Writes the run folder `dir` as the MCAP file `file` (docs/mcap.md; what `riskspace export DIR --mcap FILE "
        "--scene-rate HZ` writes; the GIL is released meanwhile). scene_rate [Hz]: the bodies, frames and witness "
        "lines at most this often (0: every row); the series have every row. Returns {'rows', 'scene_rows', "
        "'messages', 'chunks', 'bytes', 'topics': {topic: {'schema', 'messages'}}}. InputError for a damaged run "
        "folder, a negative scene rate or a file that cannot be written.");
}

}  // namespace riskspace::python
