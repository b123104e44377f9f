#include "kdes/io/archive_group.h"

namespace kdes::io {

void expectGroupType(const ModelArchive& a, const std::string& group, const std::string& type) {
  const std::string& t = a.getString(group + "/type");
  if (t != type)
    throw ModelFileError(ModelFileError::Kind::BadContent, a.source(),
                         "group '" + group + "' holds a '" + t + "', expected a '" + type + "'");
}

void badGroup(const ModelArchive& a, const std::string& group, const std::string& what) {
  throw ModelFileError(ModelFileError::Kind::BadContent, a.source(), "group '" + group + "': " + what);
}

}  // namespace kdes::io
