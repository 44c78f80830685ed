#include "handarm/runtime/view.hpp"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "handarm/io/files.hpp"
#include "handarm/runtime/view_assets.hpp"

namespace handarm::runtime {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::size_t kMaxMeshBytes = 64u << 20;
constexpr std::size_t kMaxRunJsonBytes = 16u << 20;
// A table of about a million ticks of the 15-joint hand: its page would be some 400 MB, more than a browser opens.
constexpr std::size_t kMaxTableBytes = std::size_t{1} << 30;

std::string base64(const void* data, std::size_t size) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string text;
  text.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned value =
        (bytes[i] << 16) | (i + 1 < size ? bytes[i + 1] << 8 : 0) | (i + 2 < size ? bytes[i + 2] : 0);
    text += kDigits[(value >> 18) & 63];
    text += kDigits[(value >> 12) & 63];
    text += i + 1 < size ? kDigits[(value >> 6) & 63] : '=';
    text += i + 2 < size ? kDigits[value & 63] : '=';
  }
  return text;
}

// The fields of one CSV line (RFC 4180 quotes, as io::CsvLine writes them).
void splitCsvLine(std::string_view line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  fields.push_back(std::move(field));
}

double number(const std::string& field) {
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  return end == field.c_str() ? std::nan("") : value;
}

// A CSV table of a run folder as the logger appends to it: each read() hands over the whole lines written
// since the last. Read as the run's own regular file (io::readRunFile): a FIFO, a device or a link out of the
// folder is refused, naming it.
class TableTail {
 public:
  TableTail(fs::path folder, std::string file) : folder_(std::move(folder)), file_(std::move(file)) {}

  // `row` is called for each new line after the header; when it returns false the line is kept for the
  // next read (a row of a tick the state table has not reached yet).
  void read(const std::function<bool(const std::vector<std::string>&)>& row) {
    const std::optional<std::string> rest = io::readRunFile(folder_.string(), file_, kMaxTableBytes, offset_);
    if (!rest) return;  // not written (yet)
    const std::string& text = *rest;
    std::size_t start = 0;
    for (std::size_t end = text.find('\n'); end != std::string::npos; end = text.find('\n', start)) {
      splitCsvLine(std::string_view(text).substr(start, end - start), fields_);
      if (header_.empty()) {
        header_ = fields_;
        for (std::size_t i = 0; i < header_.size(); ++i) index_[header_[i]] = static_cast<int>(i);
      } else if (fields_.size() == header_.size() && !row(fields_)) {
        break;
      }
      start = end + 1;
    }
    offset_ += start;
  }

  int column(const std::string& name) const {
    const auto found = index_.find(name);
    return found == index_.end() ? -1 : found->second;
  }
  bool started() const { return !header_.empty(); }

 private:
  fs::path folder_;
  std::string file_;
  std::size_t offset_ = 0;
  std::vector<std::string> header_;
  std::unordered_map<std::string, int> index_;
  std::vector<std::string> fields_;
};

// Columns of one table, `width` numbers per state row (nan where the table has no row of that tick).
struct NumberSeries {
  std::string name;
  std::vector<std::string> columns;
  bool exact = false;  // sent as float64 (the joint values the page's kinematics are checked on), else float32
  std::vector<double> values;
  std::vector<int> indices;  // of `columns` in the table, once its header is read
};

// A text column as the rows where its value changes: [row, value].
struct TextSeries {
  std::string name;
  std::string column;
  std::vector<std::pair<long long, std::string>> changes;
};

struct Table {
  std::string file;
  std::unique_ptr<TableTail> tail;
  std::vector<NumberSeries*> numbers;
  std::vector<TextSeries*> texts;
  bool bound = false;  // the series' column indices found in the header
};

std::vector<std::string> jointColumns(const model::Model& model, const char* prefix) {
  std::vector<std::string> columns;
  for (int i = 0; i < model.nq(); ++i) {
    const char* unit = model.jointType(i) == model::JointType::kPrismatic ? "_m" : "_rad";
    columns.push_back(prefix + model.jointName(i) + unit);
  }
  return columns;
}

// The force sensor the page draws: the force loop's, else the plant's first.
std::string forceSensor(const config::Scenario& scenario) {
  if (scenario.force.enabled) return scenario.force.sensor;
  return scenario.plant.sensors.empty() ? "" : scenario.plant.sensors.front().link;
}

// Everything the page draws over time, one entry per row of state.csv, read from the run's CSV files.
class RunSeries {
 public:
  RunSeries(const fs::path& folder, const config::Scenario& scenario) {
    const std::vector<std::string> pose = {"x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad"};
    auto with = [](const char* prefix, const std::vector<std::string>& names) {
      std::vector<std::string> columns;
      for (const std::string& name : names) columns.push_back(prefix + name);
      return columns;
    };
    const std::string sensor = forceSensor(scenario);
    numbers_ = {{"t", {"t_s"}, true, {}, {}},
                {"q", jointColumns(*scenario.model, "q_"), true, {}, {}},
                {"q_command", jointColumns(*scenario.model, "q_"), false, {}, {}},
                {"xd", with("xd_", pose), false, {}, {}},
                {"x", with("x_", pose), false, {}, {}},
                {"force", with((sensor + "_base_").c_str(), {"fx_n", "fy_n", "fz_n"}), false, {}, {}},
                {"contact", {sensor + "_contact_count"}, false, {}, {}},
                {"alpha", {"alpha1_ratio", "alpha2_ratio", "alpha3_ratio"}, false, {}, {}},
                {"error_mm", {"error_mm"}, false, {}, {}}};
    texts_ = {{"behaviour", "behaviour_name", {}}, {"phase", "phase_name", {}}};
    auto table = [&](const char* file, std::vector<NumberSeries*> numbers, std::vector<TextSeries*> texts) {
      tables_.push_back({file, std::make_unique<TableTail>(folder, file), std::move(numbers), std::move(texts)});
    };
    table("state.csv", {&numbers_[0], &numbers_[1]}, {});
    table("command.csv", {&numbers_[2]}, {});
    table("setpoint.csv", {&numbers_[3]}, {});
    table("figure.csv", {&numbers_[4], &numbers_[8]}, {});
    table("force.csv", {&numbers_[5], &numbers_[6]}, {});
    table("gains.csv", {&numbers_[7]}, {&texts_[0]});
    table("ik_status.csv", {}, {&texts_[1]});
  }

  long long rows() const { return static_cast<long long>(ticks_.size()); }

  // Reads what the logger has added since the last call: the state's rows first (they make the rows),
  // then the other tables' rows of those ticks.
  void update() {
    for (Table& table : tables_) {
      const bool is_state = &table == &tables_.front();
      table.tail->read([&](const std::vector<std::string>& fields) {
        if (!table.bound) bindColumns(table);
        const int tick_column = table.tail->column("tick");
        if (tick_column < 0) return true;
        const long long tick = std::llround(number(fields[tick_column]));
        if (is_state) addRow(tick);
        const auto found = row_of_tick_.find(tick);
        if (found == row_of_tick_.end())
          return !ticks_.empty() && tick < ticks_.back();  // a gap in the state: skip; else wait for it
        for (NumberSeries* series : table.numbers) {
          const std::size_t width = series->columns.size();
          for (std::size_t i = 0; i < width; ++i) {
            const int column = series->indices[i];
            if (column >= 0) series->values[found->second * width + i] = number(fields[column]);
          }
        }
        for (TextSeries* series : table.texts) {
          const int column = table.tail->column(series->column);
          if (column >= 0 && (series->changes.empty() || series->changes.back().second != fields[column])) {
            series->changes.emplace_back(found->second, fields[column]);
          }
        }
        return true;
      });
    }
  }

  // The rows from `from` on: float arrays as base64 (`binary`, the static page) or as JSON numbers.
  json toJson(long long from, bool binary) const {
    from = std::clamp(from, 0LL, rows());
    json out = {{"from", from}, {"rows", rows()}};
    for (const NumberSeries& series : numbers_) {
      const std::size_t width = series.columns.size();
      const double* begin = series.values.data() + from * width;
      const double* end = series.values.data() + series.values.size();
      if (!binary) {
        json values = json::array();
        for (const double* value = begin; value != end; ++value) values.push_back(*value);  // nan: null
        out[series.name] = std::move(values);
      } else if (series.exact) {
        out[series.name] = base64(begin, (end - begin) * sizeof(double));
      } else {
        const std::vector<float> narrow(begin, end);
        out[series.name] = base64(narrow.data(), narrow.size() * sizeof(float));
      }
    }
    for (const TextSeries& series : texts_) {
      json changes = json::array();
      for (const auto& [row, value] : series.changes) changes.push_back({row, value});
      out[series.name] = std::move(changes);
    }
    return out;
  }

 private:
  void bindColumns(Table& table) {
    table.bound = true;
    for (NumberSeries* series : table.numbers) {
      series->indices.clear();
      for (const std::string& column : series->columns) series->indices.push_back(table.tail->column(column));
    }
  }

  void addRow(long long tick) {
    if (row_of_tick_.count(tick)) return;
    row_of_tick_[tick] = rows();
    ticks_.push_back(tick);
    for (NumberSeries& series : numbers_) series.values.resize(ticks_.size() * series.columns.size(), std::nan(""));
  }

  std::vector<NumberSeries> numbers_;
  std::vector<TextSeries> texts_;
  std::vector<Table> tables_;
  std::vector<long long> ticks_;
  std::unordered_map<long long, long long> row_of_tick_;
};

json isometry(const Eigen::Isometry3d& pose) {
  json values = json::array();
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) values.push_back(pose.linear()(row, column));
  }
  for (int row = 0; row < 3; ++row) values.push_back(pose.translation()(row));
  return values;
}

json jsonArray(const Eigen::Ref<const Eigen::VectorXd>& values) {
  return std::vector<double>(values.begin(), values.end());
}

// A mesh a URDF names, as the model loader resolves it (relative to the URDF).
class RobotJson {
 public:
  explicit RobotJson(const model::Model& model) : model_(model) {}

  json build() {
    json frames = json::array();
    for (int index = 0; index < model_.nframes(); ++index) {
      const model::Frame& frame = model_.frame(index);
      json shapes = json::array();
      if (!frame.visuals.empty()) {
        for (const model::VisualShape& visual : frame.visuals) {
          json shape = shapeJson(visual.geometry, frame.name);
          if (visual.has_colour) shape["rgba"] = jsonArray(visual.rgba);
          shapes.push_back(std::move(shape));
        }
      } else {
        for (const model::CollisionShape& collision : frame.collisions)
          shapes.push_back(shapeJson(collision, frame.name));
      }
      frames.push_back({{"name", frame.name},
                        {"parent", frame.parent},
                        {"joint", frame.joint_name},
                        {"type", model::jointTypeName(frame.joint_type)},
                        {"origin", isometry(frame.origin)},
                        {"axis", jsonArray(frame.axis)},
                        {"q", frame.q_index},
                        {"multiplier", frame.multiplier},
                        {"offset", frame.offset},
                        {"shapes", std::move(shapes)}});
    }
    json joints = json::array();
    for (int i = 0; i < model_.nq(); ++i) joints.push_back(model_.jointName(i));
    return {{"name", model_.name()},
            {"frames", std::move(frames)},
            {"joints", std::move(joints)},
            {"meshes", std::move(meshes_)}};
  }

 private:
  json shapeJson(const model::CollisionShape& shape, const std::string& link) {
    using Type = model::CollisionShape::Type;
    json out = {{"origin", isometry(shape.origin)}};
    switch (shape.type) {
      case Type::kBox: out.update({{"type", "box"}, {"size", jsonArray(shape.box_size)}}); break;
      case Type::kCylinder:
        out.update({{"type", "cylinder"}, {"radius", shape.radius}, {"length", shape.length}});
        break;
      case Type::kSphere: out.update({{"type", "sphere"}, {"radius", shape.radius}}); break;
      case Type::kMesh:
        out.update({{"type", "mesh"}, {"mesh", mesh(shape, link)}, {"scale", jsonArray(shape.mesh_scale)}});
    }
    return out;
  }

  // The index of the mesh in `meshes_`, each file once (base64 of its bytes; the page parses STL, DAE and OBJ).
  int mesh(const model::CollisionShape& shape, const std::string& link) {
    const std::string& filename = shape.mesh_filename;
    const fs::path path = shape.mesh_path;
    const auto known = mesh_index_.find(path.string());
    if (known != mesh_index_.end()) return known->second;
    std::string bytes;
    try {
      bytes = io::readRegularFile(path.string(), "the mesh", kMaxMeshBytes);
    } catch (const io::IoError& error) {
      throw std::invalid_argument(model_.source() + ": link '" + link + "' has the mesh '" + filename +
                                  "': " + error.what());
    }
    std::string extension = path.extension().string();
    for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::string format = extension == ".stl"   ? "stl"
                               : extension == ".dae" ? "dae"
                               : extension == ".obj" ? "obj"
                                                     : "";
    if (format.empty()) {
      std::cerr << "handarm-run view: warning: " << model_.source() << ": link '" << link << "' has the mesh '"
                << filename << "', neither STL, DAE nor OBJ: the page leaves it out\n";
    }
    const int index = static_cast<int>(meshes_.size());
    meshes_.push_back({{"file", path.string()},
                       {"format", format},
                       {"data", format.empty() ? "" : base64(bytes.data(), bytes.size())}});
    mesh_index_[path.string()] = index;
    return index;
  }

  const model::Model& model_;
  json meshes_ = json::array();
  std::map<std::string, int> mesh_index_;
};

json environmentJson(const sim::Scene& scene) {
  json planes = json::array(), boxes = json::array(), spheres = json::array(), objects = json::array();
  for (const sim::PlaneObject& plane : scene.planes) {
    planes.push_back({{"name", plane.name}, {"normal", jsonArray(plane.normal)}, {"offset", plane.offset}});
  }
  for (const sim::BoxObject& box : scene.boxes) {
    boxes.push_back({{"name", box.name}, {"pose", isometry(box.pose)}, {"size", jsonArray(box.size)}});
  }
  for (const sim::SphereObject& sphere : scene.spheres) {
    spheres.push_back({{"name", sphere.name}, {"center", jsonArray(sphere.center)}, {"radius", sphere.radius}});
  }
  for (const sim::FreeObject& object : scene.free_objects) {
    const bool box = object.shape == sim::FreeObject::Shape::kBox;
    objects.push_back({{"name", object.name},
                       {"shape", box ? "box" : "cylinder"},
                       {"pose", isometry(object.pose)},
                       {"size", jsonArray(object.box_size)},
                       {"radius", object.radius},
                       {"length", object.length}});
  }
  return {{"planes", planes}, {"boxes", boxes}, {"spheres", spheres}, {"objects", objects}};
}

json taskJson(const config::Scenario& scenario) {
  const config::TaskConfig& task = scenario.task;
  const char* kinds[] = {"position", "pose", "whole_hand"};
  json out = {{"kind", kinds[static_cast<int>(task.kind)]}};
  if (task.kind == config::TaskKind::kWholeHand) {
    json fingers = json::array();
    for (const ik::GraspFinger& finger : task.fingers) {
      fingers.push_back({{"frame", finger.tip_frame}, {"point", jsonArray(finger.point)}});
    }
    out.update({{"hand_frame", task.hand_frame}, {"points", std::move(fingers)}});
  } else {
    out["points"] = json::array({{{"frame", task.frame}, {"point", jsonArray(task.point)}}});
  }
  return out;
}

// What the page knows of the run besides its rows: the robot, the scene, the task, the run's record.
json runJson(const fs::path& folder, const config::Scenario& scenario, bool live) {
  json record = json::object();
  if (const std::optional<std::string> text = io::readRunFile(folder.string(), "run.json", kMaxRunJsonBytes)) {
    try {
      record = json::parse(*text);
    } catch (const json::exception& error) {
      throw std::invalid_argument((folder / "run.json").string() + ": not JSON (" + error.what() + ")");
    }
  }
  const auto text = [&](const char* key, const char* field) {
    return record.contains(key) && record[key].is_object() && record[key].contains(field) ? record[key][field] : json();
  };
  return {{"run_id", record.value("run_id", "")},
          {"scenario", scenario.name},
          {"exit", text("exit", "name")},
          {"period_s", scenario.controller.period},
          {"expected_rows", scenario.ticks() + 1},
          {"live", live},
          {"robot", RobotJson(*scenario.model).build()},
          {"environment", environmentJson(scenario.plant.environment)},
          {"task", taskJson(scenario)},
          {"force_sensor", forceSensor(scenario)}};
}

// The page's template with its style, its scripts (three.js and its examples first) and its data in place.
std::string viewPage(const std::string& data) {
  std::string text = kViewHtml;
  const auto put = [&text](const std::string& marker, const std::string& content) {
    const std::size_t at = text.find(marker);
    if (at == std::string::npos) throw std::logic_error("view.html lacks " + marker);
    text.replace(at, marker.size(), content);
  };
  put("/*handarm:style*/", kViewCss);
  std::string scripts;
  for (const char* script : {kThreeJs, kOrbitControlsJs, kStlLoaderJs, kColladaLoaderJs, kObjLoaderJs, kViewJs}) {
    scripts += "<script>\n" + std::string(script) + "\n</script>\n";
  }
  put("<!--handarm:scripts-->", scripts);
  put("<!--handarm:data-->", data);  // its element precedes the scripts: the first marker is the template's
  return text;
}

// The page with its data, every '<' escaped: no string in the data can end or confuse its script element.
std::string page(const json& run, const json& series) {
  const std::string data = json{{"run", run}, {"series", series}}.dump();
  std::string escaped;
  escaped.reserve(data.size());
  for (const char c : data) escaped += c == '<' ? std::string("\\u003c") : std::string(1, c);  // only in strings
  return viewPage(escaped);
}

config::Scenario runScenario(const fs::path& folder, const std::string& config) {
  if (!config.empty()) return config::loadScenario(config);
  const std::optional<std::string> copy = io::runFilePath(folder.string(), "run.yaml");
  if (!copy) {
    throw std::invalid_argument("'" + folder.string() +
                                "' has no run.yaml: give the run's config with --config (a replay without --config)");
  }
  // The copy's relative paths (the robot) start where the original config was.
  std::string directory;
  if (const std::optional<std::string> text = io::readRunFile(folder.string(), "run.json", kMaxRunJsonBytes)) {
    try {
      const json record = json::parse(*text);
      const std::string original = record.at("config").value("path", "");
      if (!original.empty()) directory = fs::absolute(original).parent_path().string();
    } catch (const json::exception&) {
      // run.json without config.path (a replay): the copy's own folder, as for a run without one
    }
  }
  return config::loadScenario(*copy, directory);
}

void checkRunFolder(const fs::path& folder) {
  if (!fs::is_directory(folder)) throw std::invalid_argument("'" + folder.string() + "': no such run folder");
  if (!fs::exists(folder / "run.json") && !fs::exists(folder / "run.yaml")) {
    throw std::invalid_argument(
        "'" + folder.string() +
        "' is not a run folder: it has neither run.json nor run.yaml (give a run's output folder)");
  }
  if (!fs::exists(folder / "state.csv")) {
    throw std::invalid_argument("'" + folder.string() + "' has no state.csv: the run logged no state to show");
  }
}

}  // namespace

std::string writeRunView(const std::string& run_folder, const std::string& config) {
  checkRunFolder(run_folder);
  return writeRunView(run_folder, runScenario(run_folder, config));
}

std::string writeRunView(const std::string& run_folder, const config::Scenario& scenario) {
  const fs::path folder(run_folder);
  checkRunFolder(folder);
  const json run = runJson(folder, scenario, false);  // the robot first: a missing mesh is bad input
  RunSeries series(folder, scenario);
  series.update();
  const std::string path = (folder / "view.html").string();
  io::writeFileWhole(path, page(run, series.toJson(0, true)));
  return path;
}

struct ViewServer::State {
  std::mutex mutex;
  RunSeries series;
  std::string page;
  fs::path folder;
  httplib::Server server;
  std::thread thread;
  int port = 0;

  State(const fs::path& run_folder, const config::Scenario& scenario)
      : series(run_folder, scenario),
        page(runtime::page(runJson(run_folder, scenario, true), json::object())),
        folder(run_folder) {}
};

ViewServer::ViewServer(const std::string& run_folder, const config::Scenario& scenario, int port)
    : state_(std::make_unique<State>(run_folder, scenario)) {
  State& state = *state_;
  state.server.Get("/", [&state](const httplib::Request&, httplib::Response& response) {
    response.set_content(state.page, "text/html; charset=utf-8");
  });
  state.server.Get("/data", [&state](const httplib::Request& request, httplib::Response& response) {
    const long long from = request.has_param("from") ? std::atoll(request.get_param_value("from").c_str()) : 0;
    std::lock_guard<std::mutex> lock(state.mutex);
    state.series.update();
    json data = state.series.toJson(from, false);
    data["finished"] = fs::exists(state.folder / "run.json");
    response.set_content(data.dump(), "application/json");
  });
  state.port = port == 0 ? state.server.bind_to_any_port("127.0.0.1")
                         : (state.server.bind_to_port("127.0.0.1", port) ? port : -1);
  if (state.port <= 0) throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(port));
  state.thread = std::thread([&state] { state.server.listen_after_bind(); });
}

ViewServer::~ViewServer() {
  state_->server.stop();
  if (state_->thread.joinable()) state_->thread.join();
}

int ViewServer::port() const { return state_->port; }

}  // namespace handarm::runtime
