# Merge DMP parameter files (cdmp-formats(5)) in the order given: jq -s -f merge-dmps.jq A.json B.json
# The header (format, version, quaternion order, omega frame) must be the same in every file; the
# DMPs are concatenated; each file's provenance named its own part and is dropped; a DMP name that
# appears twice is an error, so a shard merged twice cannot pass unnoticed.
map(del(.provenance))
| (.[0] | del(.dmps)) as $head
| if length == 0 then error("no DMP files to merge")
  elif any(.[]; del(.dmps) != $head) then error("the DMP files differ in format, version or frames")
  elif ([.[].dmps[].name] | length) != ([.[].dmps[].name] | unique | length)
  then error("a DMP name appears more than once")
  else $head + {dmps: map(.dmps[])}
  end
