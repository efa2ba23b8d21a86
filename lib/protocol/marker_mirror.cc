#include "protocol/marker_mirror.h"

#include "store/sqlite.h"

namespace slb::protocol {

std::unique_ptr<store::Database> MirrorMarkers(store::Database* shared, const std::vector<std::string>& names) {
  for (const auto& name : names) shared->MarkerId(name);
  auto mirror = std::make_unique<store::Database>(":memory:");
  store::Statement read(shared->connection(), "SELECT id, name FROM markers ORDER BY id");
  store::Statement write(mirror->connection(), "INSERT INTO markers(id, name) VALUES (?, ?)");
  store::Transaction tx(mirror->connection());
  while (read.Step()) {
    write.Bind(1, read.ColumnInt64(0));
    write.Bind(2, read.ColumnText(1));
    write.Run();
  }
  tx.Commit();
  return mirror;
}

}  // namespace slb::protocol
