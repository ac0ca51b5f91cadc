// A small behaviour-tree engine (BehaviorTree.CPP semantics, as Nav2 uses them; that library is
// not packaged for Debian). Trees are built once, from code or from a text file (bt_text.hpp),
// and then ticked without allocating: children live in vectors filled at build time.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace swath::exec::bt {

enum class Status : std::uint8_t { idle, running, success, failure };
const char* to_string(Status s);

class Node {
 public:
  explicit Node(std::string name) : name_(std::move(name)) {}
  virtual ~Node() = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  Status tick(double t_s) {
    status_ = on_tick(t_s);
    return status_;
  }
  // Stops a running node (and its running descendants) and returns it to idle.
  void halt() {
    on_halt();
    status_ = Status::idle;
  }
  Status status() const { return status_; }
  const std::string& name() const { return name_; }
  virtual std::string_view kind() const = 0;
  virtual std::size_t child_count() const { return 0; }
  virtual const Node& child(std::size_t) const { return *this; }

 protected:
  virtual Status on_tick(double t_s) = 0;
  virtual void on_halt() = 0;

 private:
  std::string name_;
  Status status_ = Status::idle;
};

// A leaf that may take several ticks. Implementations override on_tick(); `starting()` tells a
// fresh start from a continuation, on_stop() is called when a running action is halted.
class Action : public Node {
 public:
  using Node::Node;
  std::string_view kind() const override { return "action"; }

 protected:
  bool starting() const { return status() != Status::running; }
  virtual void on_stop() {}
  void on_halt() final {
    if (status() == Status::running) on_stop();
  }
};

// A leaf that answers immediately: success or failure, never running.
class Condition : public Node {
 public:
  Condition(std::string name, std::function<bool(double)> predicate)
      : Node(std::move(name)), predicate_(std::move(predicate)) {}
  std::string_view kind() const override { return "condition"; }

 protected:
  Status on_tick(double t_s) override {
    return predicate_(t_s) ? Status::success : Status::failure;
  }
  void on_halt() override {}

 private:
  std::function<bool(double)> predicate_;
};

// An action from two callables (tick(t, starting) and stop()), for small leaves.
class FunctionAction : public Action {
 public:
  FunctionAction(std::string name, std::function<Status(double, bool)> tick,
                 std::function<void()> stop = {})
      : Action(std::move(name)), tick_(std::move(tick)), stop_(std::move(stop)) {}

 protected:
  Status on_tick(double t_s) override { return tick_(t_s, starting()); }
  void on_stop() override {
    if (stop_) stop_();
  }

 private:
  std::function<Status(double, bool)> tick_;
  std::function<void()> stop_;
};

class Control : public Node {
 public:
  using Node::Node;
  void add_child(Node& child) { children_.push_back(&child); }
  std::size_t child_count() const override { return children_.size(); }
  const Node& child(std::size_t i) const override { return *children_[i]; }

 protected:
  void halt_child(std::size_t i) {
    if (children_[i]->status() != Status::idle) children_[i]->halt();
  }
  void halt_children(std::size_t from = 0) {
    for (std::size_t i = from; i < children_.size(); ++i) halt_child(i);
  }
  std::vector<Node*> children_;
};

// Ticks children in order; a running child is resumed on the next tick (earlier children are
// not re-ticked); the first failure fails the sequence.
class Sequence : public Control {
 public:
  using Control::Control;
  std::string_view kind() const override { return "sequence"; }

 protected:
  Status on_tick(double t_s) override;
  void on_halt() override;

 private:
  std::size_t current_ = 0;
};

// Re-ticks every child from the first on every tick, so a condition in front can interrupt a
// running action (which is halted).
class ReactiveSequence : public Control {
 public:
  using Control::Control;
  std::string_view kind() const override { return "reactive_sequence"; }

 protected:
  Status on_tick(double t_s) override;
  void on_halt() override { halt_children(); }
};

// Tries children in order until one succeeds; resumes a running child.
class Fallback : public Control {
 public:
  using Control::Control;
  std::string_view kind() const override { return "fallback"; }

 protected:
  Status on_tick(double t_s) override;
  void on_halt() override;

 private:
  std::size_t current_ = 0;
};

// Nav2's RecoveryNode: two children, the task and its recovery. When the task fails and the
// budget allows, the recovery runs; a retry is counted only when the recovery succeeds, then the
// task runs again. A failing recovery or an exhausted budget fails the node.
//
// The retries are a budget across halts: a safety stop halts the whole tree and restarts it, and
// a count that each halt refilled would never run out for a robot that keeps tripping. Only the
// first child's success or refill() (the caller's sign of real progress, or the operator's
// reset) refills it; exhausted() tells a node that failed with every retry spent.
class Recovery : public Control {
 public:
  Recovery(std::string name, int retries) : Control(std::move(name)), retries_(retries) {}
  std::string_view kind() const override { return "recovery"; }
  int retries() const { return retries_; }
  int retries_used() const { return used_; }
  bool exhausted() const { return exhausted_; }
  void refill() {
    used_ = 0;
    exhausted_ = false;
  }

 protected:
  Status on_tick(double t_s) override;
  void on_halt() override;

 private:
  int retries_;
  int used_ = 0;
  bool exhausted_ = false;
  std::size_t current_ = 0;
};

// Nav2's RoundRobin: one child per attempt, moving on after each finished child and keeping its
// position between attempts (so successive recoveries escalate); fails only when every child
// failed in a row.
class RoundRobin : public Control {
 public:
  using Control::Control;
  std::string_view kind() const override { return "round_robin"; }
  std::size_t position() const { return current_; }

 protected:
  Status on_tick(double t_s) override;
  void on_halt() override;

 private:
  std::size_t current_ = 0;
  std::size_t failed_in_row_ = 0;
};

// A node that forwards to the root of another tree (a subtree such as NavigateRoute).
class Subtree : public Node {
 public:
  Subtree(std::string name, Node& root) : Node(std::move(name)), root_(&root) {}
  std::string_view kind() const override { return "subtree"; }
  std::size_t child_count() const override { return 1; }
  const Node& child(std::size_t) const override { return *root_; }

 protected:
  Status on_tick(double t_s) override { return root_->tick(t_s); }
  void on_halt() override {
    if (root_->status() != Status::idle) root_->halt();
  }

 private:
  Node* root_;
};

// Owns the nodes of one tree. make() is for build time only.
class Tree {
 public:
  template <typename T, typename... Args>
  T& make(Args&&... args) {
    auto node = std::make_unique<T>(std::forward<Args>(args)...);
    T& ref = *node;
    nodes_.push_back(std::move(node));
    return ref;
  }
  Node& adopt(std::unique_ptr<Node> node) {
    nodes_.push_back(std::move(node));
    return *nodes_.back();
  }
  void set_root(Node& root) { root_ = &root; }
  Node* root() const { return root_; }
  Status tick(double t_s) { return root_->tick(t_s); }
  void halt() {
    if (root_->status() != Status::idle) root_->halt();
  }
  // The first node with this name (for tests and status reporting), or nullptr.
  Node* find(std::string_view name) const;
  // Every node of this kind ("recovery", ...), in build order (build time, not per tick).
  std::vector<Node*> find_kind(std::string_view kind) const;

 private:
  std::vector<std::unique_ptr<Node>> nodes_;
  Node* root_ = nullptr;
};

// One line per node, indented by depth: "kind name". Equal text means equal shape.
std::string describe(const Node& root);

}  // namespace swath::exec::bt
