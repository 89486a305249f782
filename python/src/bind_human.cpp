// Human recordings (the readers and the plain-format writer), the body model, and the sensing model (a
// HumanTrack's truth and sensed snapshots), and people in scenes.
#include <memory>

#include "common.hpp"
#include "riskspace/human.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/simulator.hpp"

namespace riskspace::python {
namespace {

std::vector<std::string> jointNames() {
  std::vector<std::string> out;
  for (int j = 0; j < kHumanJoints; ++j) out.emplace_back(humanJointName(static_cast<HumanJoint>(j)));
  return out;
}
std::vector<std::string> segmentNames() {
  std::vector<std::string> out;
  for (int s = 0; s < kHumanSegments; ++s) out.emplace_back(humanSegmentName(static_cast<HumanSegment>(s)));
  return out;
}
HumanSegment segmentArg(const std::string& name) {
  const HumanSegment s = humanSegmentFromName(name);
  if (s == HumanSegment::Count) fail("segment", name, "unknown body segment");
  return s;
}

// (frames, joints, 3) positions and (frames, joints) states of a recording.
py::array_t<double> positions(const HumanRecording& r) {
  py::array_t<double> out({static_cast<py::ssize_t>(r.frames.size()), py::ssize_t(kHumanJoints), py::ssize_t(3)});
  auto o = out.mutable_unchecked<3>();
  for (size_t f = 0; f < r.frames.size(); ++f)
    for (int j = 0; j < kHumanJoints; ++j)
      for (int k = 0; k < 3; ++k) o(static_cast<py::ssize_t>(f), j, k) = r.frames[f].position[static_cast<size_t>(j)][k];
  return out;
}
template <class States>
py::array_t<std::uint8_t> statesArray(const States& s) {
  py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(s.size()));
  auto o = out.mutable_unchecked<1>();
  for (size_t j = 0; j < s.size(); ++j) o(static_cast<py::ssize_t>(j)) = static_cast<std::uint8_t>(s[j]);
  return out;
}
template <size_t N>
Eigen::MatrixX3d rows(const std::array<Eigen::Vector3d, N>& a) {
  return pointsToArray(a);
}

}  // namespace

void bindHuman(py::module_& m) {
  m.attr("HUMAN_JOINTS") = jointNames();
  m.attr("HUMAN_SEGMENTS") = segmentNames();
  py::enum_<JointState>(m, "JointState", "A joint's tracking state in a frame (arrays hold these as uint8 0, 1, 2).")
      .value("missing", JointState::Missing)
      .value("inferred", JointState::Inferred)
      .value("tracked", JointState::Tracked);
  bindEnum<RecordingFormat>(m, "RecordingFormat", "auto, kinect2_csv, bvh, openpose3d, riskspace_csv, azure_kinect_csv, zed_csv, mediapipe_jsonl, openpose_json.");
  py::class_<RecordingOptions>(m, "RecordingOptions", "format, frame_rate_hz (formats without timestamps), length_scale [m per unit; 0: the format's], body_id.")
      .def(py::init([](RecordingFormat f, double rate, double scale, long long body) { return RecordingOptions{f, rate, scale, body}; }),
           py::arg("format") = RecordingFormat::Auto, py::arg("frame_rate_hz") = 0.0, py::arg("length_scale") = 0.0, py::arg("body_id") = -1)
      .def_readwrite("format", &RecordingOptions::format)
      .def_readwrite("frame_rate_hz", &RecordingOptions::frame_rate_hz)
      .def_readwrite("length_scale", &RecordingOptions::length_scale)
      .def_readwrite("body_id", &RecordingOptions::body_id);
  py::class_<RecordingReport>(m, "RecordingReport", "What a reader found, counted.")
      .def_readonly("frames", &RecordingReport::frames)
      .def_readonly("lines", &RecordingReport::lines)
      .def_readonly("nan_joints", &RecordingReport::nan_joints)
      .def_readonly("untracked_joints", &RecordingReport::untracked_joints)
      .def_readonly("inferred_joints", &RecordingReport::inferred_joints)
      .def_readonly("out_of_order_frames", &RecordingReport::out_of_order_frames)
      .def_readonly("gaps", &RecordingReport::gaps)
      .def_readonly("longest_gap_s", &RecordingReport::longest_gap_s)
      .def_readonly("notes", &RecordingReport::notes);
  py::class_<HumanRecording, std::shared_ptr<HumanRecording>>(m, "HumanRecording",
                                                              "A skeleton recording in the sensor's frame [m], times [s] from the "
                                                              "first frame; joints in HUMAN_JOINTS order.")
      .def_readonly("source", &HumanRecording::source)
      .def_readonly("format", &HumanRecording::format)
      .def_readonly("nominal_rate_hz", &HumanRecording::nominal_rate_hz)
      .def_readonly("report", &HumanRecording::report)
      .def_property_readonly("duration", &HumanRecording::duration, "[s]")
      .def_property_readonly("num_frames", [](const HumanRecording& r) { return r.frames.size(); })
      .def_property_readonly("times", [](const HumanRecording& r) {
        Eigen::VectorXd t(static_cast<Eigen::Index>(r.frames.size()));
        for (size_t f = 0; f < r.frames.size(); ++f) t[static_cast<Eigen::Index>(f)] = r.frames[f].t;
        return t;
      }, "(frames,) [s]")
      .def_property_readonly("positions", &positions, "(frames, joints, 3) [m], sensor frame (meaningless where missing).")
      .def_property_readonly("states", [](const HumanRecording& r) {
        py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(r.frames.size()), py::ssize_t(kHumanJoints)});
        auto o = out.mutable_unchecked<2>();
        for (size_t f = 0; f < r.frames.size(); ++f)
          for (int j = 0; j < kHumanJoints; ++j) o(static_cast<py::ssize_t>(f), j) = static_cast<std::uint8_t>(r.frames[f].state[static_cast<size_t>(j)]);
        return out;
      }, "(frames, joints) uint8: 0 missing, 1 inferred, 2 tracked.")
      .def_property_readonly("has", [](const HumanRecording& r) { return std::vector<bool>(r.has.begin(), r.has.end()); },
                             "(joints,) the joints the format provides.");
  m.def("read_recording", [](const std::string& path, const RecordingOptions& o) { return std::make_shared<HumanRecording>(readRecording(path, o)); },
        py::arg("path"), py::arg("options") = RecordingOptions{}, "Reads a recording; InputError (file, line, column, value) when it cannot.");
  m.def("read_recording_text", [](const std::string& text, const std::string& source, const RecordingOptions& o) {
    return std::make_shared<HumanRecording>(readRecordingText(text, source, o));
  }, py::arg("text"), py::arg("source") = "python", py::arg("options") = RecordingOptions{});
  m.def("write_riskspace_csv", &writeRiskspaceCsv, py::arg("recording"), "The plain format's text (docs/human-formats.md).");

  m.def("default_segment_radius", [](const std::string& s) { return defaultSegmentRadius(segmentArg(s)); }, py::arg("segment"), "[m]");
  py::class_<HumanBodyOptions>(m, "HumanBodyOptions", "Per-segment radii [m] and which segments to build.")
      .def(py::init<>())
      .def("set_radius", [](HumanBodyOptions& o, const std::string& s, double r) {
        if (!(r > 0) || !std::isfinite(r)) fail("radius", std::to_string(r), "must be > 0");
        o.radius[static_cast<size_t>(segmentArg(s))] = r;
      }, py::arg("segment"), py::arg("radius"))
      .def("set_enabled", [](HumanBodyOptions& o, const std::string& s, bool e) { o.enabled[static_cast<size_t>(segmentArg(s))] = e; },
           py::arg("segment"), py::arg("enabled"))
      .def_property_readonly("radius", [](const HumanBodyOptions& o) { return std::vector<double>(o.radius.begin(), o.radius.end()); })
      .def_property_readonly("enabled", [](const HumanBodyOptions& o) { return std::vector<bool>(o.enabled.begin(), o.enabled.end()); });
  py::class_<HumanSegmentSpec>(m, "HumanSegmentSpec", "One capsule of the body model: segment, its joints a and b, radius [m].")
      .def_property_readonly("segment", [](const HumanSegmentSpec& s) { return std::string(humanSegmentName(s.segment)); })
      .def_property_readonly("a", [](const HumanSegmentSpec& s) { return std::string(humanJointName(s.a)); })
      .def_property_readonly("b", [](const HumanSegmentSpec& s) { return std::string(humanJointName(s.b)); })
      .def_readonly("radius", &HumanSegmentSpec::radius);
  m.def("human_body_model", [](const std::vector<bool>& has, const HumanBodyOptions& o) {
    if (has.size() != static_cast<size_t>(kHumanJoints)) fail("has", std::to_string(has.size()) + " entries", "one per HUMAN_JOINTS entry");
    std::array<bool, kHumanJoints> h{};
    for (size_t j = 0; j < h.size(); ++j) h[j] = has[j];
    return humanBodyModel(h, o);
  }, py::arg("has"), py::arg("options") = HumanBodyOptions{}, "The segments a skeleton with these joints gives.");

  bindEnum<RecordingEnd>(m, "RecordingEnd", "vanish, hold, loop.");
  bindEnum<HumanPrediction>(m, "HumanPrediction", "hold, constant_velocity, smoothed.");
  bindEnum<InferredPolicy>(m, "InferredPolicy", "inflate, hold, drop, use.");
  bindEnum<HumanStatus>(m, "HumanStatus", "absent, tracking, stale.");
  py::class_<HumanPlacement>(m, "HumanPlacement", "sensor (4x4 world_T_sensor), time_offset [s], time_scale, end.")
      .def(py::init<>())
      .def_property("sensor", [](const HumanPlacement& p) { return toMatrix(p.sensor); },
                    [](HumanPlacement& p, const Eigen::Matrix4d& T) { p.sensor = toIsometry(T, "sensor"); })
      .def_readwrite("time_offset", &HumanPlacement::time_offset)
      .def_readwrite("time_scale", &HumanPlacement::time_scale)
      .def_readwrite("end", &HumanPlacement::end);
  py::class_<HumanSensing>(m, "HumanSensing", "The sensing model (docs/humans.md); times in s, lengths in m.")
      .def(py::init<>())
      .def_readwrite("prediction", &HumanSensing::prediction)
      .def_readwrite("latency", &HumanSensing::latency)
      .def_readwrite("horizon", &HumanSensing::horizon)
      .def_readwrite("velocity_time_constant", &HumanSensing::velocity_time_constant)
      .def_readwrite("acceleration_time_constant", &HumanSensing::acceleration_time_constant)
      .def_readwrite("measurement_noise", &HumanSensing::measurement_noise)
      .def_readwrite("velocity_noise", &HumanSensing::velocity_noise)
      .def_readwrite("acceleration", &HumanSensing::acceleration)
      .def_readwrite("inferred", &HumanSensing::inferred)
      .def_readwrite("inflate_by", &HumanSensing::inflate_by)
      .def_readwrite("timeout", &HumanSensing::timeout);
  py::class_<HumanTrackOptions>(m, "HumanTrackOptions", "body, placement, sensing.")
      .def(py::init<>())
      .def_readwrite("body", &HumanTrackOptions::body)
      .def_readwrite("placement", &HumanTrackOptions::placement)
      .def_readwrite("sensing", &HumanTrackOptions::sensing);

  py::class_<HumanSnapshot>(m, "HumanSnapshot",
                            "The person at one instant (world frame): position, velocity, acceleration (joints, 3); "
                            "state (joints,) uint8; segment ends p0, p1 (segments, 3), their velocities, radius "
                            "(segments,) [m], visible (segments,) bool; status, frame, arrived.")
      .def_readonly("status", &HumanSnapshot::status)
      .def_readonly("time", &HumanSnapshot::time)
      .def_readonly("frame_time", &HumanSnapshot::frame_time)
      .def_readonly("frame", &HumanSnapshot::frame)
      .def_readonly("arrived", &HumanSnapshot::arrived)
      .def_readonly("hidden", &HumanSnapshot::hidden)
      .def_readonly("inflated", &HumanSnapshot::inflated)
      .def_property_readonly("position", [](const HumanSnapshot& s) { return rows(s.position); })
      .def_property_readonly("velocity", [](const HumanSnapshot& s) { return rows(s.velocity); })
      .def_property_readonly("acceleration", [](const HumanSnapshot& s) { return rows(s.acceleration); })
      .def_property_readonly("state", [](const HumanSnapshot& s) { return statesArray(s.state); })
      .def_property_readonly("p0", [](const HumanSnapshot& s) {
        std::array<Eigen::Vector3d, kHumanSegments> a;
        for (size_t i = 0; i < a.size(); ++i) a[i] = s.segments[i].p0;
        return rows(a);
      })
      .def_property_readonly("p1", [](const HumanSnapshot& s) {
        std::array<Eigen::Vector3d, kHumanSegments> a;
        for (size_t i = 0; i < a.size(); ++i) a[i] = s.segments[i].p1;
        return rows(a);
      })
      .def_property_readonly("v0", [](const HumanSnapshot& s) {
        std::array<Eigen::Vector3d, kHumanSegments> a;
        for (size_t i = 0; i < a.size(); ++i) a[i] = s.segments[i].v0;
        return rows(a);
      })
      .def_property_readonly("v1", [](const HumanSnapshot& s) {
        std::array<Eigen::Vector3d, kHumanSegments> a;
        for (size_t i = 0; i < a.size(); ++i) a[i] = s.segments[i].v1;
        return rows(a);
      })
      .def_property_readonly("radius", [](const HumanSnapshot& s) {
        Eigen::VectorXd r(kHumanSegments);
        for (int i = 0; i < kHumanSegments; ++i) r[i] = s.segments[static_cast<size_t>(i)].radius;
        return r;
      })
      .def_property_readonly("visible", [](const HumanSnapshot& s) {
        std::vector<bool> v;
        for (const auto& g : s.segments) v.push_back(g.visible);
        return v;
      });

  py::class_<HumanTrack, std::shared_ptr<HumanTrack>>(m, "HumanTrack",
                                                      "A recorded person placed in the world with the sensing model: "
                                                      "truth(t) (the recording interpolated) and sensed(t) (what the "
                                                      "controller sees).")
      .def(py::init([](const HumanRecording& r, const HumanTrackOptions& o) { return std::make_shared<HumanTrack>(r, o); }), py::arg("recording"),
           py::arg("options") = HumanTrackOptions{})
      .def_property_readonly("segments", &HumanTrack::segments)
      .def_property_readonly("notes", &HumanTrack::notes)
      .def_property_readonly("start_time", &HumanTrack::startTime)
      .def_property_readonly("end_time", &HumanTrack::endTime)
      .def("truth", [](const HumanTrack& t, double time) {
        HumanSnapshot s;
        t.truth(time, s);
        return s;
      }, py::arg("t"))
      .def("sensed", [](const HumanTrack& t, double time) {
        HumanSnapshot s;
        t.sensed(time, s);
        return s;
      }, py::arg("t"));

  py::class_<HumanBodies>(m, "HumanBodies", "A person in a scene: name and the scene body of each of its track's segments.")
      .def_readonly("name", &HumanBodies::name)
      .def_readonly("bodies", &HumanBodies::bodies);
  m.def("add_person_to_scene", [](Scene& scene, const std::string& name, const std::shared_ptr<HumanTrack>& track) {
    return addPersonToScene(scene, name, track);
  }, py::arg("scene"), py::arg("name"), py::arg("track"), "Adds one capsule per segment, named '<name>/<segment>'.");
  m.def("place_person", [](const HumanBodies& person, const Scene& scene, const HumanSnapshot& snap, SceneState& state) {
    if (state.bodies.size() != scene.bodies.size()) fail("scene_state", "", "made for another scene");
    for (int b : person.bodies)
      if (b < 0 || b >= static_cast<int>(scene.bodies.size())) fail("person", person.name, "its bodies are not in this scene");
    return placePerson(person, scene, snap, state);
  }, py::arg("person"), py::arg("scene"), py::arg("snapshot"), py::arg("scene_state"),
        "Writes a snapshot into a SceneState; True when a segment of a present person is hidden.");
}

}  // namespace riskspace::python
