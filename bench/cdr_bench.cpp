// What it costs to read a recorded sample as a table's row, against the code fastddsgen
// generates for the type (the reference: compiled for this one type, no names, no text), in
// one run: a 1 kHz robot state and a 60 kB camera image. Three ways of the type-driven codec:
// the YAML tree flattened into fields (what `bag export` did), the fields read straight from
// the bytes (what it does), and the same with long sequences skipped as their size (its table).
//
//   hubot_cdr_bench [--rounds N] [--samples N]
#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <memory>
#include <string>
#include <vector>

#include "hubot/idl/cdr.hpp"
#include "hubot/idl/msgs.hpp"

using Clock = std::chrono::steady_clock;

namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

template <class T>
Payload serialized(T sample) {
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support(
      hubot::find_type(hubot::type_name_of<T>)->create_support());
  Payload p(support->getSerializedSizeProvider(&sample)());
  if (!support->serialize(&sample, &p)) std::exit(1);
  return p;
}

/// The old export: the tree, then its leaves (sequences of numbers over 16 as their size).
void tree_leaves(const YAML::Node& v, const std::string& name, hubot::cdr::Fields& out) {
  if (v.IsMap()) {
    for (const auto& kv : v)
      tree_leaves(
          kv.second,
          name.empty() ? kv.first.as<std::string>() : name + "." + kv.first.as<std::string>(), out);
  } else if (v.IsSequence()) {
    if (v.size() > 16 && v[0].IsScalar()) {
      out.emplace_back(name + ".size", std::to_string(v.size()));
      return;
    }
    for (std::size_t i = 0; i < v.size(); ++i)
      tree_leaves(v[i], name + "[" + std::to_string(i) + "]", out);
  } else {
    out.emplace_back(name, v.as<std::string>());
  }
}

template <class F>
double ns_per_sample(int samples, F&& read) {
  const auto t0 = Clock::now();
  for (int i = 0; i < samples; ++i) read();
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / samples;
}

template <class T>
void measure(const char* what, const T& sample, int rounds, int samples) {
  const std::string type(hubot::type_name_of<T>);
  Payload p = serialized(sample);
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support(
      hubot::find_type(type)->create_support());
  const auto& lib = hubot::type_library();
  hubot::cdr::Fields fields;
  std::size_t columns = 0;
  const char* names[] = {"generated (fastddsgen)", "tree, then its leaves", "fields from the bytes",
                         "fields, long sequences skipped"};
  std::vector<std::vector<double>> ns(4);
  for (int r = 0; r < rounds; ++r) {  // the four ways alternate, round by round
    ns[0].push_back(ns_per_sample(samples, [&] {
      T out;
      p.pos = 0;
      if (!support->deserialize(&p, &out)) std::exit(1);
    }));
    ns[1].push_back(ns_per_sample(samples, [&] {
      fields.clear();
      tree_leaves(hubot::cdr::decode(lib, type, p.data, p.length), "", fields);
    }));
    ns[2].push_back(ns_per_sample(
        samples, [&] { hubot::cdr::decode_fields(lib, type, p.data, p.length, fields); }));
    ns[3].push_back(ns_per_sample(samples, [&] {
      hubot::cdr::decode_fields(lib, type, p.data, p.length, fields, {.longest_sequence = 16});
      columns = fields.size();
    }));
  }
  std::printf("%s (%s, %u bytes; %zu columns in the table)\n", what, type.c_str(), p.length,
              columns);
  std::vector<double> median(4);
  for (std::size_t k = 0; k < 4; ++k) {
    std::sort(ns[k].begin(), ns[k].end());
    median[k] = ns[k][ns[k].size() / 2];
  }
  for (std::size_t k = 0; k < 4; ++k)
    std::printf("  %-32s %12.0f ns a sample  x%.1f the generated code's\n", names[k], median[k],
                median[k] / median[0]);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 7, samples = 2000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rounds" && i + 1 < argc)
      rounds = std::atoi(argv[++i]);
    else if (a == "--samples" && i + 1 < argc)
      samples = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: hubot_cdr_bench [--rounds N] [--samples N]\n");
      return 2;
    }
  }
  if (rounds < 1 || samples < 1) {
    std::fprintf(stderr, "hubot_cdr_bench: --rounds and --samples must be at least 1\n");
    return 2;
  }
  hubot::msg::RobotState state;
  state.header().frame_id("raven_gold");
  for (auto& arm : state.arms()) arm.tip().position().x(0.0123456789);
  hubot::msg::CompressedImage image;
  image.header().frame_id("camera_left");
  image.format("jpeg");
  image.data().resize(60000);
  for (std::size_t i = 0; i < image.data().size(); ++i)
    image.data()[i] = static_cast<std::uint8_t>(i * 31);
  std::printf("median of %d rounds\n", rounds);
  measure("robot state", state, rounds, samples);
  measure("camera image", image, rounds, std::max(1, samples / 50));
  return 0;
}
