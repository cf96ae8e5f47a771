// The dedicated error for files innik cannot read: a model, checkpoint or
// dataset cache that is missing, truncated, corrupt, of a future format
// version, or for another robot. what() names the file and the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace innik {

class FileError : public std::runtime_error {
 public:
  FileError(std::string path, std::string problem)
      : std::runtime_error(path + ": " + problem),
        path_(std::move(path)),
        problem_(std::move(problem)) {}
  const std::string& path() const { return path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string path_, problem_;
};

}  // namespace innik
