// Demonstration CSV reading and writing, with errors that name file, line and column.
#include "hubot/learning/demonstration.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "hubot/core/files.hpp"
#include "hubot/core/rig.hpp"

namespace hubot::learning {

const std::array<std::string_view, 1 + kRobotDims + kVisionDims>& csv_columns() {
  static const std::array<std::string_view, 1 + kRobotDims + kVisionDims> cols = {
      "t",     "l_x",   "l_y",   "l_z",   "l_qx",  "l_qy",  "l_qz",    "l_qw",  "l_grasp", "r_x",
      "r_y",   "r_z",   "r_qx",  "r_qy",  "r_qz",  "r_qw",  "r_grasp", "lm0_x", "lm0_y",   "lm0_z",
      "lm1_x", "lm1_y", "lm1_z", "lm2_x", "lm2_y", "lm2_z", "lm3_x",   "lm3_y", "lm3_z"};
  return cols;
}

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  for (auto& s : out) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? "" : s.substr(b, e - b + 1);
  }
  return out;
}

/// A demonstration from rows of t, robot data and vision data (the CSV's column order).
using Row = std::array<double, 1 + kRobotDims + kVisionDims>;
Demonstration from_rows(const std::string& name, const std::vector<Row>& rows) {
  Demonstration d;
  d.name = name;
  const auto n = static_cast<Eigen::Index>(rows.size());
  d.t.resize(n);
  d.robot.resize(n, kRobotDims);
  d.vision.resize(n, kVisionDims);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    d.t(i) = r[0];
    for (int c = 0; c < kRobotDims; ++c) d.robot(i, c) = r[static_cast<std::size_t>(1 + c)];
    for (int c = 0; c < kVisionDims; ++c)
      d.vision(i, c) = r[static_cast<std::size_t>(1 + kRobotDims + c)];
  }
  return d;
}

}  // namespace

namespace {

/// What is physically wrong with a sample, as a message and the index (in csv_columns()) of
/// the column at fault; empty if nothing. Quaternions within the tolerance are normalised.
std::string implausible(std::array<double, 1 + kRobotDims + kVisionDims>& row,
                        const double* previous_t, std::size_t& column, const Rig& rig) {
  if (previous_t && row[0] - *previous_t > kMaxSampleGap) {
    column = 0;
    return "a gap of " + std::to_string(row[0] - *previous_t) +
           " s after the previous sample (at most " + std::to_string(kMaxSampleGap) + " s)";
  }
  for (std::size_t a = 0; a < 2; ++a) {
    const auto c = static_cast<std::size_t>(1 + arm_column(static_cast<int>(a)));  // after t
    if (const int axis =
            rig.outside_axis(static_cast<int>(a), Eigen::Vector3d(row[c], row[c + 1], row[c + 2]));
        axis >= 0) {
      column =
          c + static_cast<std::size_t>(axis);  // the coordinate that is out, not the arm's first
      return std::string("the tool is outside the ") + rig.arms[a].name +
             " arm's workspace (rig '" + rig.name + "')";
    }
    const std::size_t q = c + ArmColumns::kOrientation;
    const double norm = std::sqrt(row[q] * row[q] + row[q + 1] * row[q + 1] +
                                  row[q + 2] * row[q + 2] + row[q + 3] * row[q + 3]);
    if (std::abs(norm - 1.0) > kQuaternionTolerance) {
      column = c + ArmColumns::kQw;
      return "the orientation is not a unit quaternion (norm " + std::to_string(norm) +
             ", tolerance " + std::to_string(kQuaternionTolerance) + ")";
    }
    for (std::size_t k = 0; k < 4; ++k) row[q + k] /= norm;
    if (!rig.jaw_inside(static_cast<int>(a), row[c + ArmColumns::kGrasp])) {
      column = c + ArmColumns::kGrasp;
      return "the jaw angle is out of range (" + std::to_string(rig.arms[a].jaw_min) + " to " +
             std::to_string(rig.arms[a].jaw_max) + " rad)";
    }
  }
  for (std::size_t k = 1 + kRobotDims; k < row.size(); ++k)
    if (std::abs(row[k]) > kMaxMarkerDistance) {
      column = k;
      return "a marker further than " + std::to_string(kMaxMarkerDistance) + " m";
    }
  return {};
}

}  // namespace

Demonstration parse_csv(const std::string& text_in, const std::string& name, const Rig& rig) {
  // A byte-order mark (spreadsheets write one) is not part of the first column's name.
  const std::string text = text_in.rfind("\xEF\xBB\xBF", 0) == 0 ? text_in.substr(3) : text_in;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  auto fail = [&](int line_at, int col, const std::string& msg) -> DataError {
    std::string where = name + ":" + std::to_string(line_at);
    if (col > 0) where += ":" + std::to_string(col);
    return DataError(where + ": " + msg);
  };
  // Header, after what the file says of itself: "# rig: NAME, frame: task" (write_csv's).
  std::vector<std::string> header;
  std::string recorded_rig;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.rfind("#", 0) == 0) {
      if (const auto at = line.find("rig: "); at != std::string::npos)
        recorded_rig = line.substr(at + 5, line.find_first_of(", \t\r", at + 5) - (at + 5));
      if (const auto at = line.find("frame: "); at != std::string::npos) {
        const std::string frame =
            line.substr(at + 7, line.find_first_of(", \t\r", at + 7) - (at + 7));
        if (frame != kTaskFrame)
          throw fail(
              line_no, 0,
              "in the frame '" + frame + "', not the task frame '" + std::string(kTaskFrame) + "'");
      }
      continue;
    }
    header = split(line);
    break;
  }
  if (!recorded_rig.empty() && recorded_rig != rig.name)
    throw fail(line_no, 0,
               "demonstrated on the rig '" + recorded_rig + "', and this is '" + rig.name +
                   "': its task frame is another's (give that rig's file, or demonstrate again)");
  if (header.empty())
    throw DataError(name + ": empty file; expected a header row starting with 't'");
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < header.size(); ++i) index.emplace(header[i], static_cast<int>(i));
  std::array<int, 1 + kRobotDims + kVisionDims> col_of{};
  std::string missing;
  for (std::size_t c = 0; c < csv_columns().size(); ++c) {
    auto it = index.find(std::string(csv_columns()[c]));
    if (it == index.end())
      missing += (missing.empty() ? "" : ", ") + std::string(csv_columns()[c]);
    else
      col_of[c] = it->second;
  }
  if (!missing.empty()) throw fail(line_no, 0, "missing column(s): " + missing);

  std::vector<std::array<double, 1 + kRobotDims + kVisionDims>> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (rows.size() >= kMaxDemonstrationSamples)
      throw fail(line_no, 0,
                 "more than " + std::to_string(kMaxDemonstrationSamples) +
                     " samples (two hours at 50 Hz): a demonstration is one task");
    const auto fields = split(line);
    if (fields.size() != header.size())
      throw fail(line_no, 0,
                 std::to_string(fields.size()) + " fields, but the header has " +
                     std::to_string(header.size()));
    std::array<double, 1 + kRobotDims + kVisionDims> row{};
    for (std::size_t c = 0; c < col_of.size(); ++c) {
      const std::string& f = fields[static_cast<std::size_t>(col_of[c])];
      const int col = col_of[c] + 1;
      double v = 0;
      const char* b = f.data();
      const char* e = f.data() + f.size();
      if (!f.empty() && *b == '+') ++b;
      const auto r = std::from_chars(b, e, v);
      const std::string colname(csv_columns()[c]);
      if (f.empty() || r.ec != std::errc() || r.ptr != e)
        throw fail(line_no, col, "'" + f + "' is not a number (column '" + colname + "')");
      if (!std::isfinite(v))
        throw fail(line_no, col, "non-finite value '" + f + "' (column '" + colname + "')");
      row[c] = v;
    }
    if (!rows.empty() && !(row[0] > rows.back()[0]))
      throw fail(line_no, col_of[0] + 1,
                 "time " + fields[static_cast<std::size_t>(col_of[0])] +
                     " s is not after the previous sample's");
    std::size_t bad = 0;
    if (const std::string why =
            implausible(row, rows.empty() ? nullptr : &rows.back()[0], bad, rig);
        !why.empty())
      throw fail(line_no, col_of[bad] + 1,
                 why + " (column '" + std::string(csv_columns()[bad]) + "')");
    rows.push_back(row);
  }
  if (static_cast<Eigen::Index>(rows.size()) < kMinSamples)
    throw DataError(name + ": only " + std::to_string(rows.size()) +
                    " samples; a demonstration needs at least " + std::to_string(kMinSamples));
  Demonstration d = from_rows(name, rows);
  d.rig = rig.name;
  return d;
}

std::string read_input(const std::string& path, std::size_t max_bytes, const std::string& what) {
  if (const std::string why = files::refuse_input(path, max_bytes); !why.empty()) {
    if (why.find("cannot read") != std::string::npos)
      throw DataError(path + ": cannot read the " + what);
    throw DataError(why);
  }
  try {
    return files::read_text(path, max_bytes);
  } catch (const std::exception& e) {
    throw DataError(e.what());
  }
}

Demonstration read_csv(const std::string& path, const Rig& rig) {
  return parse_csv(read_input(path, files::kMaxCsvBytes, "file"), path, rig);
}

std::string to_csv(const Demonstration& d) {
  std::ostringstream out;
  out.precision(17);
  if (!d.rig.empty()) out << "# rig: " << d.rig << ", frame: " << kTaskFrame << "\n";
  for (std::size_t c = 0; c < csv_columns().size(); ++c) out << (c ? "," : "") << csv_columns()[c];
  out << "\n";
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    out << d.t(i);
    for (int c = 0; c < kRobotDims; ++c) out << "," << d.robot(i, c);
    for (int c = 0; c < kVisionDims; ++c) out << "," << d.vision(i, c);
    out << "\n";
  }
  return out.str();
}

void write_csv(const Demonstration& d, const std::string& path) {
  files::AtomicFile out(path);  // never half a file where a good one was
  std::string why;
  if (!(out.stream() << to_csv(d)) || !out.commit(&why))
    throw DataError(why.empty() ? path + ": cannot write the file" : why);
}

void validate(const Demonstration& d) {
  if (d.robot.rows() != d.size() || d.vision.rows() != d.size() || d.robot.cols() != kRobotDims ||
      d.vision.cols() != kVisionDims)
    throw DataError(d.name + ": expected " + std::to_string(d.size()) + " x " +
                    std::to_string(kRobotDims) + " robot and x " + std::to_string(kVisionDims) +
                    " vision data");
  if (d.size() < kMinSamples)
    throw DataError(d.name + ": only " + std::to_string(d.size()) +
                    " samples; a demonstration needs at least " + std::to_string(kMinSamples));
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d.t(i)) || !d.robot.row(i).allFinite() || !d.vision.row(i).allFinite())
      throw DataError(d.name + ": sample " + std::to_string(i) + " has a non-finite value");
    if (i > 0 && !(d.t(i) > d.t(i - 1)))
      throw DataError(d.name + ": sample " + std::to_string(i) + ": time does not increase");
  }
}

void DemonstrationBuilder::robot(const RobotRow& x, bool valid) {
  robot_ = x;
  robot_valid_ = valid;
}

void DemonstrationBuilder::marker(int id, const Eigen::Vector3d& p) {
  if (id < 0 || id >= kMarkers) return;
  markers_[static_cast<std::size_t>(id)] = p;
  seen_[static_cast<std::size_t>(id)] = true;
}

bool DemonstrationBuilder::sample(double t) {
  if (!robot_valid_ || full()) return false;
  for (bool s : seen_)
    if (!s) return false;  // every marker is needed for segmentation
  std::array<double, 1 + kRobotDims + kVisionDims> row;
  row[0] = t;
  for (int c = 0; c < kRobotDims; ++c) row[static_cast<std::size_t>(1 + c)] = robot_(c);
  for (int m = 0; m < kMarkers; ++m)
    for (int c = 0; c < 3; ++c)
      row[static_cast<std::size_t>(1 + kRobotDims + 3 * m + c)] =
          markers_[static_cast<std::size_t>(m)](c);
  for (double v : row)
    if (!std::isfinite(v)) return false;
  rows_.push_back(row);
  return true;
}

void check_physics(const Demonstration& d, const Rig& rig) {
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    std::array<double, 1 + kRobotDims + kVisionDims> row{};
    row[0] = d.t(i);
    for (Eigen::Index c = 0; c < kRobotDims; ++c)
      row[static_cast<std::size_t>(1 + c)] = d.robot(i, c);
    for (Eigen::Index c = 0; c < kVisionDims; ++c)
      row[static_cast<std::size_t>(1 + kRobotDims + c)] = d.vision(i, c);
    const double previous = i > 0 ? d.t(i - 1) : 0;
    std::size_t bad = 0;
    if (const std::string why = implausible(row, i > 0 ? &previous : nullptr, bad, rig);
        !why.empty())
      throw DataError(d.name + ": sample " + std::to_string(i) + ": " + why + " (" +
                      std::string(csv_columns()[bad]) + ")");
  }
}

Demonstration DemonstrationBuilder::finish(const std::string& name, const Rig& rig) const {
  if (full())
    throw DataError(name + ": longer than " + std::to_string(kMaxDemonstrationSamples) +
                    " samples (two hours at 50 Hz): samples after it were not kept; a "
                    "demonstration is one task");
  Demonstration d = from_rows(name, rows_);
  d.rig = rig.name;
  validate(d);
  check_physics(d, rig);
  return d;
}

}  // namespace hubot::learning
