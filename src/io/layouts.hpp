// The content detection of the trajectory layouts beyond CSV and HDF5, for the layout table
// (src/io/trajectory_io.cpp; robomimic datasets are told apart by the HDF5 reader, which opens
// the file once), and the CSV reader of a stream. Private to src/io.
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

}  // namespace cdmp::io
