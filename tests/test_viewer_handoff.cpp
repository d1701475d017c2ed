// The viewer's snapshot hand-off (app/viewer/snapshot_channel.h): a publisher and a
// consumer on two threads. The consumer must always see a complete, consistent value;
// neither side may be held up when the other stalls. Run under DECM_TSAN as well.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <numeric>
#include <thread>
#include <vector>

#include "app/viewer/snapshot_channel.h"

using decm::app::CommandQueue;
using decm::app::SnapshotChannel;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {
// A value whose parts must agree: every element and the checksum derive from seq.
struct Payload {
  std::uint64_t seq = 0;
  std::vector<std::uint64_t> data;
  std::uint64_t checksum = 0;
  static std::shared_ptr<const Payload> make(std::uint64_t s, std::size_t n = 4096) {
    auto p = std::make_shared<Payload>();
    p->seq = s;
    p->data.assign(n, s * 2654435761u);
    p->checksum = std::accumulate(p->data.begin(), p->data.end(), std::uint64_t{0});
    return p;
  }
  bool consistent() const {
    if (data.size() != 4096) return false;
    for (auto v : data)
      if (v != seq * 2654435761u) return false;
    return std::accumulate(data.begin(), data.end(), std::uint64_t{0}) == checksum;
  }
};
}  // namespace

TEST_CASE("channel: empty before the first publish, then the latest value") {
  SnapshotChannel<Payload> ch;
  CHECK(ch.latest() == nullptr);
  CHECK(ch.seq() == 0);
  ch.publish(Payload::make(1));
  ch.publish(Payload::make(2));
  REQUIRE(ch.latest() != nullptr);
  CHECK(ch.latest()->seq == 2);
  CHECK(ch.seq() == 2);
}

TEST_CASE("channel: a value nobody holds is freed when replaced") {
  SnapshotChannel<Payload> ch;
  auto first = Payload::make(1);
  std::weak_ptr<const Payload> w = first;
  ch.publish(std::move(first));
  auto held = ch.latest();
  ch.publish(Payload::make(2));
  CHECK_FALSE(w.expired());  // the consumer still holds it, and it is intact
  CHECK(held->consistent());
  held.reset();
  CHECK(w.expired());
}

TEST_CASE("channel: the consumer always gets a complete, consistent value") {
  SnapshotChannel<Payload> ch;
  std::atomic<bool> stop{false};
  std::uint64_t published = 0;
  std::thread publisher([&] {
    while (!stop.load()) ch.publish(Payload::make(++published));
  });
  std::uint64_t reads = 0, bad = 0, backwards = 0, last = 0;
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < 300ms) {
    auto p = ch.latest();
    if (!p) continue;
    ++reads;
    if (!p->consistent()) ++bad;
    if (p->seq < last) ++backwards;
    last = p->seq;
  }
  stop.store(true);
  publisher.join();
  CHECK(reads > 100);
  CHECK(published > 100);
  CHECK(bad == 0);
  CHECK(backwards == 0);
  CHECK(ch.latest()->seq == published);
}

TEST_CASE("channel: a stalled consumer does not hold the publisher up") {
  SnapshotChannel<Payload> ch;
  ch.publish(Payload::make(1));
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> published{1};
  std::atomic<bool> held{false};
  std::thread consumer([&] {
    auto p = ch.latest();  // keeps a value for a long "frame"
    held.store(true);
    std::this_thread::sleep_for(300ms);
    CHECK(p->consistent());
    CHECK(p->seq >= 1);
  });
  while (!held.load()) std::this_thread::yield();
  const std::uint64_t before = published.load();
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < 150ms) {
    ch.publish(Payload::make(published.load() + 1));
    published.fetch_add(1);
  }
  const std::uint64_t during = published.load() - before;
  consumer.join();
  stop.store(true);
  CHECK(during > 50);  // it kept publishing while the consumer slept with a value in hand
  CHECK(ch.latest()->seq == published.load());
}

TEST_CASE("channel: a stalled publisher does not hold the consumer up") {
  SnapshotChannel<Payload> ch;
  ch.publish(Payload::make(7));
  std::atomic<bool> go{false};
  std::thread publisher([&] {
    go.store(true);
    std::this_thread::sleep_for(300ms);  // a long step
    ch.publish(Payload::make(8));
  });
  while (!go.load()) std::this_thread::yield();
  double worst_ms = 0;
  std::uint64_t reads = 0;
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < 200ms) {
    const auto a = Clock::now();
    auto p = ch.latest();
    worst_ms = std::max(worst_ms, std::chrono::duration<double, std::milli>(Clock::now() - a).count());
    REQUIRE(p);
    CHECK(p->seq == 7);
    ++reads;
  }
  publisher.join();
  CHECK(reads > 1000);
  CHECK(worst_ms < 50);  // never waits for the step (generous for sanitizer builds)
  CHECK(ch.latest()->seq == 8);
}

TEST_CASE("command queue: nothing lost or reordered between producers and the engine") {
  CommandQueue<int> q;
  constexpr int kPerProducer = 20000;
  std::atomic<int> done{0};
  auto producer = [&](int base) {
    for (int i = 0; i < kPerProducer; ++i) q.push(base + i);
    done.fetch_add(1);
  };
  std::thread a(producer, 0), b(producer, 1000000);
  std::vector<int> got;
  while (done.load() < 2 || !got.empty()) {
    auto batch = q.drain();
    if (batch.empty() && done.load() == 2) break;
    got.insert(got.end(), batch.begin(), batch.end());
  }
  a.join();
  b.join();
  for (int v : q.drain()) got.push_back(v);
  REQUIRE(got.size() == 2 * kPerProducer);
  int next_a = 0, next_b = 1000000;
  bool ordered = true;
  for (int v : got) {
    if (v < 1000000) ordered = ordered && v == next_a++;
    else ordered = ordered && v == next_b++;
  }
  CHECK(ordered);
  CHECK(q.drain().empty());
}
