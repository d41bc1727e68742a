// The fixed-capacity ring of past rollouts.
#include <catch2/catch.hpp>

#include "iwpgpe/ring_buffer.hpp"

using iwpgpe::RingBuffer;

TEST_CASE("an empty ring has no elements to index") {
  RingBuffer<int, 4> ring;
  CHECK(ring.empty());
  CHECK_FALSE(ring.full());
  CHECK(ring.size() == 0U);
  CHECK(ring.capacity() == 4U);
  CHECK(ring.newest(0) == nullptr);
  CHECK(ring.oldest(0) == nullptr);
}

TEST_CASE("elements are indexed by age, newest first, until the ring is full") {
  RingBuffer<int, 4> ring;
  CHECK_FALSE(ring.push(1));
  CHECK_FALSE(ring.push(2));
  CHECK_FALSE(ring.push(3));
  REQUIRE(ring.size() == 3U);
  CHECK(*ring.newest(0) == 3);
  CHECK(*ring.newest(2) == 1);
  CHECK(ring.newest(3) == nullptr);
  CHECK(*ring.oldest(0) == 1);
  CHECK(ring.at_age(1) == 2);
  CHECK_FALSE(ring.push(4));
  CHECK(ring.full());
}

TEST_CASE("pushing into a full ring overwrites the oldest element and wraps around") {
  RingBuffer<int, 3> ring;
  for (int v = 1; v <= 3; ++v) { (void)ring.push(v); }
  CHECK(ring.push(4));  // evicts 1
  CHECK(ring.push(5));  // evicts 2
  REQUIRE(ring.size() == 3U);
  CHECK(*ring.oldest(0) == 3);
  CHECK(*ring.oldest(2) == 5);
  CHECK(*ring.newest(0) == 5);
  CHECK(*ring.newest(2) == 3);
  // many wraps keep the order
  for (int v = 6; v <= 100; ++v) { (void)ring.push(v); }
  CHECK(*ring.newest(0) == 100);
  CHECK(*ring.newest(1) == 99);
  CHECK(*ring.newest(2) == 98);
}

TEST_CASE("a ring of capacity one always holds the newest element") {
  RingBuffer<int, 1> ring;
  CHECK_FALSE(ring.push(7));
  CHECK(ring.full());
  CHECK(ring.push(8));
  CHECK(ring.size() == 1U);
  CHECK(*ring.newest(0) == 8);
  CHECK(*ring.oldest(0) == 8);
  CHECK(ring.newest(1) == nullptr);
}

TEST_CASE("clear empties the ring and pushing starts over") {
  RingBuffer<int, 2> ring;
  (void)ring.push(1);
  (void)ring.push(2);
  ring.clear();
  CHECK(ring.empty());
  CHECK_FALSE(ring.push(3));
  CHECK(*ring.newest(0) == 3);
  CHECK(ring.size() == 1U);
}
