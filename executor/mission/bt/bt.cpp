#include "executor/mission/bt/bt.hpp"

namespace swath::exec::bt {

const char* to_string(Status s) {
  switch (s) {
    case Status::idle: return "idle";
    case Status::running: return "running";
    case Status::success: return "success";
    case Status::failure: return "failure";
  }
  return "?";
}

Status Sequence::on_tick(double t_s) {
  while (current_ < children_.size()) {
    const Status s = children_[current_]->tick(t_s);
    if (s == Status::running) return Status::running;
    if (s == Status::failure) {
      halt_children();
      current_ = 0;
      return Status::failure;
    }
    ++current_;
  }
  halt_children();
  current_ = 0;
  return Status::success;
}

void Sequence::on_halt() {
  halt_children();
  current_ = 0;
}

Status ReactiveSequence::on_tick(double t_s) {
  for (std::size_t i = 0; i < children_.size(); ++i) {
    const Status s = children_[i]->tick(t_s);
    if (s == Status::running) {
      halt_children(i + 1);
      return Status::running;
    }
    if (s == Status::failure) {
      halt_children();
      return Status::failure;
    }
  }
  halt_children();
  return Status::success;
}

Status Fallback::on_tick(double t_s) {
  while (current_ < children_.size()) {
    const Status s = children_[current_]->tick(t_s);
    if (s == Status::running) return Status::running;
    if (s == Status::success) {
      halt_children();
      current_ = 0;
      return Status::success;
    }
    ++current_;
  }
  halt_children();
  current_ = 0;
  return Status::failure;
}

void Fallback::on_halt() {
  halt_children();
  current_ = 0;
}

Status Recovery::on_tick(double t_s) {
  while (current_ < children_.size() && used_ <= retries_) {
    const Status s = children_[current_]->tick(t_s);
    if (s == Status::running) return Status::running;
    if (current_ == 0) {
      if (s == Status::success) {
        on_halt();
        refill();
        return Status::success;
      }
      if (used_ >= retries_ || children_.size() < 2) {
        exhausted_ = children_.size() >= 2;
        break;
      }
      halt_child(0);
      current_ = 1;
    } else {
      if (s == Status::failure) break;
      halt_child(1);
      ++used_;
      current_ = 0;
    }
  }
  on_halt();
  return Status::failure;
}

void Recovery::on_halt() {
  halt_children();
  current_ = 0;  // the retries spent are kept: see the class comment
}

Status RoundRobin::on_tick(double t_s) {
  const std::size_t n = children_.size();
  while (failed_in_row_ < n) {
    const Status s = children_[current_]->tick(t_s);
    if (s == Status::running) return Status::running;
    if (++current_ == n) current_ = 0;
    if (s == Status::success) {
      failed_in_row_ = 0;
      halt_children();
      return Status::success;
    }
    ++failed_in_row_;
  }
  on_halt();
  return Status::failure;
}

void RoundRobin::on_halt() {
  halt_children();
  failed_in_row_ = 0;  // the position is kept on purpose
}

namespace {
const Node* find_in(const Node& n, std::string_view name) {
  if (n.name() == name) return &n;
  for (std::size_t i = 0; i < n.child_count(); ++i) {
    if (const Node* f = find_in(n.child(i), name)) return f;
  }
  return nullptr;
}

void describe_into(const Node& n, int depth, std::string& out) {
  out.append(static_cast<std::size_t>(2 * depth), ' ');
  out.append(n.kind());
  out.push_back(' ');
  out.append(n.name());
  if (const auto* r = dynamic_cast<const Recovery*>(&n)) {
    out.append(" retries=").append(std::to_string(r->retries()));
  }
  out.push_back('\n');
  if (n.kind() == "subtree") return;  // the subtree is described where it is defined
  for (std::size_t i = 0; i < n.child_count(); ++i) describe_into(n.child(i), depth + 1, out);
}
}  // namespace

Node* Tree::find(std::string_view name) const {
  if (root_ == nullptr) return nullptr;
  return const_cast<Node*>(find_in(*root_, name));
}

std::vector<Node*> Tree::find_kind(std::string_view kind) const {
  std::vector<Node*> out;
  for (const auto& n : nodes_) {
    if (n->kind() == kind) out.push_back(n.get());
  }
  return out;
}

std::string describe(const Node& root) {
  std::string out;
  describe_into(root, 0, out);
  return out;
}

}  // namespace swath::exec::bt
