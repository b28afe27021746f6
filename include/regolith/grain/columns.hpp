// Per-grain columns that follow the grains (no physics: the bookkeeping a coupling needs,
// e.g. a gas-cell index, a delivered impulse or the dissipation account of
// Bajpai et al. 2024 eq. (10), kept per grain while the DEM sorts grains by cell
// and removes departed ones).
//
// GrainColumns holds named, typed columns, one value per grain; Dem::reorder permutes them
// with the store (new grain k is old grain new_to_old[k]), and grains inserted later get
// the column's fill value. A ColumnHandle<T> is the cheap way back to a column.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::grain {

/// A column of GrainColumns holding T per grain.
template <class T>
struct ColumnHandle {
  std::size_t index;
};

struct CheckpointAccess;  // grain/checkpoint.hpp

class GrainColumns {
 public:
  GrainColumns() = default;
  GrainColumns(const GrainColumns& o) { copy_from(o); }
  GrainColumns& operator=(const GrainColumns& o) {
    if (this != &o) copy_from(o);
    return *this;
  }
  GrainColumns(GrainColumns&&) noexcept = default;
  GrainColumns& operator=(GrainColumns&&) noexcept = default;
  ~GrainColumns() = default;

  /// Adds a column of n values (fill), names unique. T must be copyable (not bool: a
  /// std::vector<bool> has no span).
  template <class T>
  ColumnHandle<T> add(std::string name, Index n, T fill = T{}) {
    static_assert(!std::is_same_v<T, bool>, "use char or std::uint8_t for flags");
    require(!name.empty(), "a grain column needs a name");
    for (const auto& c : cols_)
      if (c->name == name) throw invalid_argument("regolith: a grain column named '" + name + "' exists already");
    auto c = std::make_unique<Column<T>>();
    c->name = std::move(name);
    c->fill = fill;
    c->data.assign(static_cast<std::size_t>(n), fill);
    cols_.push_back(std::move(c));
    return {cols_.size() - 1};
  }

  template <class T>
  [[nodiscard]] std::span<T> get(ColumnHandle<T> h) {
    return std::span<T>(column<T>(h.index).data);
  }
  template <class T>
  [[nodiscard]] std::span<const T> get(ColumnHandle<T> h) const {
    return std::span<const T>(const_cast<GrainColumns*>(this)->column<T>(h.index).data);
  }
  /// The column of that name and type; throws invalid_argument if there is none.
  template <class T>
  [[nodiscard]] ColumnHandle<T> find(const std::string& name) const {
    for (std::size_t k = 0; k < cols_.size(); ++k)
      if (cols_[k]->name == name && dynamic_cast<const Column<T>*>(cols_[k].get()) != nullptr) return {k};
    throw invalid_argument("regolith: no grain column named '" + name + "' of the requested type");
  }
  [[nodiscard]] std::size_t size() const noexcept { return cols_.size(); }

  /// Grains appended: new values take each column's fill value.
  void resize(Index n) {
    for (auto& c : cols_) c->resize(static_cast<std::size_t>(n));
  }
  /// New grain k is old grain new_to_old[k] (grains not named are dropped).
  void permute(std::span<const Index> new_to_old) {
    for (auto& c : cols_) c->permute(new_to_old);
  }

 private:
  friend struct CheckpointAccess;
  struct Base {
    std::string name;
    virtual ~Base() = default;
    // The values as bytes, for a checkpoint (nullptr for a type that is not trivially copyable).
    [[nodiscard]] virtual std::size_t element_bytes() const noexcept = 0;
    [[nodiscard]] virtual void* bytes() noexcept = 0;
    [[nodiscard]] virtual std::size_t count() const noexcept = 0;
    virtual void resize(std::size_t n) = 0;
    virtual void permute(std::span<const Index> new_to_old) = 0;
    [[nodiscard]] virtual std::unique_ptr<Base> clone() const = 0;
  };
  template <class T>
  struct Column final : Base {
    std::vector<T> data;
    T fill{};
    [[nodiscard]] std::size_t element_bytes() const noexcept override { return sizeof(T); }
    [[nodiscard]] void* bytes() noexcept override {
      if constexpr (std::is_trivially_copyable_v<T>)
        return data.data();
      else
        return nullptr;
    }
    [[nodiscard]] std::size_t count() const noexcept override { return data.size(); }
    void resize(std::size_t n) override { data.resize(n, fill); }
    void permute(std::span<const Index> new_to_old) override {
      std::vector<T> out(new_to_old.size());
      for (std::size_t k = 0; k < new_to_old.size(); ++k) out[k] = data[static_cast<std::size_t>(new_to_old[k])];
      data.swap(out);
    }
    [[nodiscard]] std::unique_ptr<Base> clone() const override { return std::make_unique<Column<T>>(*this); }
  };

  template <class T>
  Column<T>& column(std::size_t k) {
    require(k < cols_.size(), "grain column handle must belong to this simulation");
    auto* c = dynamic_cast<Column<T>*>(cols_[k].get());
    require(c != nullptr, "grain column handle must match the column's type");
    return *c;
  }
  void copy_from(const GrainColumns& o) {
    cols_.clear();
    for (const auto& c : o.cols_) cols_.push_back(c->clone());
  }

  std::vector<std::unique_ptr<Base>> cols_;
};

}  // namespace regolith::grain
