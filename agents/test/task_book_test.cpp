#include "mrtmp/agents/task_book.h"

#include <gtest/gtest.h>

namespace mrtmp::agents {
namespace {

AllocatedTask Pick(const std::string& target, std::uint64_t epoch) {
  AllocatedTask t;
  t.task.target = target;
  t.epoch = epoch;
  return t;
}

AllocatedTask Clear(const std::string& target, std::vector<std::string> objects,
                    std::uint64_t epoch) {
  AllocatedTask t = Pick(target, epoch);
  t.task.kind = Task::Kind::kClear;
  t.task.objects = std::move(objects);
  return t;
}

std::string NextKey(const TaskBook& book) {
  const AllocatedTask* t = book.Next();
  return t ? TaskBook::Key(*t) : "none";
}

TEST(TaskBookTest, RunsTheShareInOrderAndEachTaskOnce) {
  TaskBook book;
  EXPECT_EQ(NextKey(book), "none");
  book.Assign({Clear("t2", {"o1"}, 1), Pick("t1", 1)});
  EXPECT_EQ(NextKey(book), "clear/1/t2");
  book.Finish(*book.Next(), true);
  EXPECT_EQ(NextKey(book), "pick/t1");
  book.Finish(*book.Next(), true);
  EXPECT_EQ(NextKey(book), "none");
  // A newer allocation that still lists a picked target does not pick it again.
  book.Assign({Pick("t1", 2), Pick("t3", 2)});
  EXPECT_EQ(NextKey(book), "pick/t3");
}

// Another work cell's allocation is merged into the published one: this robot's items come
// again with the epoch they were handed out in, and what failed stays given up.
TEST(TaskBookTest, AnotherCellsAllocationRetriesNothingAndClearsNothingAgain) {
  TaskBook book;
  book.Assign({Clear("t2", {"o1"}, 3), Pick("t1", 3)});
  book.Finish(*book.Next(), true);   // the clearing
  book.Finish(*book.Next(), false);  // the pick failed
  EXPECT_EQ(NextKey(book), "none");
  book.Assign({Clear("t2", {"o1"}, 3), Pick("t1", 3)});  // merged under epoch 4
  EXPECT_EQ(NextKey(book), "none");
}

// The allocator heard of the failure and hands the target out again, in a newer allocation
// of this cell: the pick runs again; so does a clearing a newer allocation asks for.
TEST(TaskBookTest, ANewerItemRunsAFailedTaskAgain) {
  TaskBook book;
  book.Assign({Clear("t2", {"o1"}, 3), Pick("t1", 3)});
  book.Finish(*book.Next(), true);
  book.Finish(*book.Next(), false);
  book.Assign({Clear("t2", {"o1"}, 5), Pick("t1", 5)});
  EXPECT_EQ(NextKey(book), "clear/5/t2");
  book.Finish(*book.Next(), true);
  EXPECT_EQ(NextKey(book), "pick/t1");
  book.Finish(*book.Next(), false);
  book.Assign({Pick("t1", 5)});
  EXPECT_EQ(NextKey(book), "none") << "failed under epoch 5: not again for epoch 5";
}

TEST(TaskBookTest, HoldsTellsWhetherATaskIsStillThisRobots) {
  TaskBook book;
  book.Assign({Pick("t1", 1), Clear("t2", {"o1"}, 1)});
  Task pick_t1 = Pick("t1", 0).task;
  Task clear_t2 = Clear("t2", {}, 0).task;
  Task pick_t2 = Pick("t2", 0).task;
  EXPECT_TRUE(book.Holds(pick_t1));
  EXPECT_TRUE(book.Holds(clear_t2));
  EXPECT_FALSE(book.Holds(pick_t2));
  book.Assign({Clear("t2", {"o1"}, 2)});
  EXPECT_FALSE(book.Holds(pick_t1));
}

// The cell allocated again (epoch 5, still holding t1 for this robot) while the pick of
// epoch 3 ran, and then the pick failed: epoch 5 did not know of the failure, so another
// cell's merge that carries it does not retry it; epoch 6 does.
TEST(TaskBookTest, AnAllocationMadeWhileTheTaskRanDoesNotAnswerItsFailure) {
  TaskBook book;
  book.Assign({Pick("t1", 3)});
  const AllocatedTask running = *book.Next();
  book.Assign({Pick("t1", 5)});
  book.Finish(running, false);
  book.Assign({Pick("t1", 5)});
  EXPECT_EQ(NextKey(book), "none");
  book.Assign({Pick("t1", 6)});
  EXPECT_EQ(NextKey(book), "pick/t1");
}

// A restarted allocator: resumed from its journal, it hands out the allocation it had under
// the same epoch (the clearing done is not done again, the failed pick is retried); a
// fresh one counts from 1 (its first allocation retries what failed).
TEST(TaskBookTest, ANewAllocatorRetriesWhatFailedAndKeepsWhatWasCleared) {
  TaskBook book;
  book.Assign({Clear("t2", {"o1"}, 7), Pick("t1", 7)});
  book.Finish(*book.Next(), true);
  book.Finish(*book.Next(), false);
  book.ForgetEpochs();
  book.Assign({Clear("t2", {"o1"}, 7), Pick("t1", 7)});
  EXPECT_EQ(NextKey(book), "pick/t1");
  book.Finish(*book.Next(), false);
  book.ForgetEpochs();
  book.Assign({Pick("t1", 1)});
  EXPECT_EQ(NextKey(book), "pick/t1");
}

}  // namespace
}  // namespace mrtmp::agents
