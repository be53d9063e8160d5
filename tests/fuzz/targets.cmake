# The fuzz targets, one per reader: built as libFuzzer binaries by
# tests/fuzz/CMakeLists.txt (tools/fuzz.sh), and as replay programs run by
# ctest over their corpus and regression inputs (tests/CMakeLists.txt).
set(GAZEBAKE_FUZZ_TARGETS
  audio character corbillon face_layout face_regions fit gltf_viewer head manifest model rig scene track
  text_escape viewer_csv viewer_json)
