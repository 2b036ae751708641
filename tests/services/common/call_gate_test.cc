#include "services/common/call_gate.h"

#include <grpcpp/server_context.h>

#include <atomic>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

TEST(CallGate, RefusesPastTheLimitNamingTheFlagAndFreesOnRelease) {
  CallGate gate(BearerTokenChecker({}), 2);
  grpc::ServerContext context;
  absl::StatusOr<CallGate::Ticket> a = gate.Admit(context);
  absl::StatusOr<CallGate::Ticket> b = gate.Admit(context);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(gate.in_flight(), 2);

  absl::StatusOr<CallGate::Ticket> c = gate.Admit(context);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(c.status().message(), HasSubstr("--max_concurrent_calls 2"));
  EXPECT_EQ(gate.in_flight(), 2);  // a refusal holds no slot

  CallGate::Ticket copy = *a;  // copies share one slot
  a->reset();
  EXPECT_EQ(gate.in_flight(), 2);
  copy.reset();
  EXPECT_EQ(gate.in_flight(), 1);
  EXPECT_TRUE(gate.Admit(context).ok());  // freed, and released at once
  EXPECT_EQ(gate.in_flight(), 1);
}

TEST(CallGate, ATokenIsCheckedBeforeASlotIsTaken) {
  CallGate gate(BearerTokenChecker({"tok"}), 1);
  grpc::ServerContext context;  // no metadata
  absl::StatusOr<CallGate::Ticket> t = gate.Admit(context);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(gate.in_flight(), 0);
  EXPECT_TRUE(gate.requires_token());
}

TEST(AdmitCall, ANullGateAdmitsEverything) {
  grpc::ServerContext context;
  EXPECT_TRUE(AdmitCall(nullptr, context).ok());
}

TEST(CallGate, ConcurrentAdmissionsNeverExceedTheLimit) {
  constexpr int kLimit = 3;
  CallGate gate(BearerTokenChecker({}), kLimit);
  std::atomic<int> held{0};
  std::atomic<int> most{0};
  std::atomic<int> admitted{0};
  std::atomic<int> refused{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      grpc::ServerContext context;
      for (int i = 0; i < 2000; ++i) {
        absl::StatusOr<CallGate::Ticket> ticket = gate.Admit(context);
        if (!ticket.ok()) {
          ++refused;
          continue;
        }
        ++admitted;
        const int now = ++held;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        --held;  // before the ticket goes
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_LE(most.load(), kLimit);
  EXPECT_EQ(admitted + refused, 8 * 2000);
  EXPECT_GT(admitted.load(), 0);
  EXPECT_EQ(gate.in_flight(), 0);
}

using Metadata = std::multimap<grpc::string_ref, grpc::string_ref>;

TEST(CallGate, StreamsFromOneClientStopAtMaxStreamsPerClient) {
  CallGate gate(BearerTokenChecker({}), CallGateOptions{
                                            .max_concurrent_calls = 100,
                                            .max_streams_per_client = 2,
                                        });
  const Metadata md;
  absl::StatusOr<CallGate::Ticket> a =
      gate.Admit(md, "ipv4:10.0.0.1:5000", CallKind::kStream);
  absl::StatusOr<CallGate::Ticket> b =
      gate.Admit(md, "ipv4:10.0.0.1:5001", CallKind::kStream);
  ASSERT_TRUE(a.ok() && b.ok());
  // Another connection (port) of the same address is the same client.
  absl::StatusOr<CallGate::Ticket> c =
      gate.Admit(md, "ipv4:10.0.0.1:5002", CallKind::kStream);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(c.status().message(), HasSubstr("--max_streams_per_client 2"));
  EXPECT_THAT(c.status().message(), HasSubstr("10.0.0.1"));
  EXPECT_EQ(gate.in_flight(), 2);  // a refusal holds nothing
  EXPECT_EQ(gate.streams(), 2);

  // Other clients' streams and this client's unary calls are not counted.
  EXPECT_TRUE(gate.Admit(md, "ipv4:10.0.0.2:5000", CallKind::kStream).ok());
  EXPECT_TRUE(gate.Admit(md, "ipv4:10.0.0.1:5003", CallKind::kUnary).ok());

  a->reset();
  EXPECT_EQ(gate.streams(), 1);
  EXPECT_TRUE(gate.Admit(md, "ipv4:10.0.0.1:5004", CallKind::kStream).ok());
  b->reset();
  EXPECT_EQ(gate.in_flight(), 0);
  EXPECT_EQ(gate.streams(), 0);
}

TEST(CallGate, StreamsLeaveTheReservedSlotsToUnaryCalls) {
  CallGate gate(BearerTokenChecker({}), CallGateOptions{
                                            .max_concurrent_calls = 4,
                                            .reserved_unary_calls = 1,
                                        });
  const Metadata md;
  std::vector<CallGate::Ticket> held;
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<CallGate::Ticket> t = gate.Admit(
        md, absl::StrCat("ipv4:10.0.0.", i, ":1"), CallKind::kStream);
    ASSERT_TRUE(t.ok()) << t.status();
    held.push_back(*t);
  }
  absl::StatusOr<CallGate::Ticket> stream =
      gate.Admit(md, "ipv4:10.0.0.9:1", CallKind::kStream);
  ASSERT_FALSE(stream.ok());
  EXPECT_EQ(stream.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(stream.status().message(), HasSubstr("--unary_reserved_calls 1"));
  EXPECT_FALSE(gate.saturated());

  absl::StatusOr<CallGate::Ticket> unary =
      gate.Admit(md, "ipv4:10.0.0.9:1", CallKind::kUnary);
  ASSERT_TRUE(unary.ok()) << unary.status();
  EXPECT_TRUE(gate.saturated());
  absl::StatusOr<CallGate::Ticket> more =
      gate.Admit(md, "ipv4:10.0.0.9:1", CallKind::kUnary);
  ASSERT_FALSE(more.ok());
  EXPECT_THAT(more.status().message(), HasSubstr("--max_concurrent_calls 4"));
  unary->reset();
  EXPECT_FALSE(gate.saturated());
}

TEST(CallGate, AReserveAsLargeAsTheLimitStillLeavesStreamsOneSlot) {
  CallGate gate(BearerTokenChecker({}), CallGateOptions{
                                            .max_concurrent_calls = 2,
                                            .reserved_unary_calls = 5,
                                        });
  const Metadata md;
  absl::StatusOr<CallGate::Ticket> a =
      gate.Admit(md, "ipv4:10.0.0.1:1", CallKind::kStream);
  EXPECT_TRUE(a.ok());
  EXPECT_FALSE(gate.Admit(md, "ipv4:10.0.0.2:1", CallKind::kStream).ok());
}

TEST(CallGate, ConcurrentStreamsNeverExceedEitherLimit) {
  constexpr int kPerClient = 3;
  constexpr int kStreams = 6;  // 8 less 2 reserved
  CallGate gate(BearerTokenChecker({}),
                CallGateOptions{.max_concurrent_calls = 8,
                                .reserved_unary_calls = 2,
                                .max_streams_per_client = kPerClient});
  std::atomic<int> held{0}, most{0};
  std::atomic<int> held_by_client[4] = {};
  std::atomic<int> most_by_client{0};
  auto raise = [](std::atomic<int>& m, int now) {
    int seen = m.load();
    while (now > seen && !m.compare_exchange_weak(seen, now)) {
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < 16; ++t) {  // 4 threads a client, each limit exceeded
    threads.emplace_back([&, t] {
      const int client = t % 4;
      const std::string peer = absl::StrCat("ipv6:[::", client + 1, "]:1");
      for (int i = 0; i < 2000; ++i) {
        absl::StatusOr<CallGate::Ticket> ticket =
            gate.Admit(Metadata(), peer, CallKind::kStream);
        if (!ticket.ok()) continue;
        raise(most, ++held);
        raise(most_by_client, ++held_by_client[client]);
        --held_by_client[client];
        --held;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_LE(most.load(), kStreams);
  EXPECT_LE(most_by_client.load(), kPerClient);
  EXPECT_EQ(gate.in_flight(), 0);
  EXPECT_EQ(gate.streams(), 0);
}

TEST(ClientAddress, DropsThePortAndTheMappedPrefix) {
  EXPECT_EQ(ClientAddress("ipv4:10.0.0.7:40112"), "10.0.0.7");
  EXPECT_EQ(ClientAddress("ipv6:[::1]:40112"), "::1");
  EXPECT_EQ(ClientAddress("ipv6:%5B::1%5D:40112"), "::1");
  EXPECT_EQ(ClientAddress("ipv6:[2001:db8::5]:1"), "2001:db8::5");
  EXPECT_EQ(ClientAddress("ipv6:[::ffff:10.0.0.7]:40112"), "10.0.0.7");
  EXPECT_EQ(ClientAddress("unix:/run/radish.sock"), "unix:/run/radish.sock");
  EXPECT_EQ(ClientAddress(""), "");
}

}  // namespace
}  // namespace radish
