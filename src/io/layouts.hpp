// The content detection of the trajectory layouts beyond CSV and HDF5, for the layout table
// (src/io/trajectory_io.cpp; robomimic datasets are told apart by the HDF5 reader, which opens
// the file once), the CSV reader of a stream and the reader of a file under another name.
// Private to src/io.
#pragma once

#include <string>
#include <string_view>

#include "cdmp/io/trajectory_io.hpp"

namespace cdmp::io {

class InputStream;

/// Whether `bytes` start with the .npy signature "\x93NUMPY" (src/io/npy.cpp).
bool has_npy_signature(std::string_view bytes);

/// read_csv of an input read as it streams, each demo handed to `sink` as soon as it is read and
/// checked, with count 0 (src/io/csv.cpp).
void read_csv_each(InputStream& in, const std::string& name, const ReadOptions& options,
                   const DemoSink& sink);

/// for_each_trajectory of the file `path`, named `name` in messages: a copy of an input read
/// from there (ReplayableInputs' spooled stdin) reads as the input itself would, named as it is
/// (src/io/trajectory_io.cpp).
void for_each_trajectory_named(const std::string& path, const std::string& name,
                               const ReadOptions& options, const DemoSink& sink);

}  // namespace cdmp::io
