// Independent checks of the product exports (engine/formats/product_xyz.hpp,
// product_geojson.hpp), run from the unit tests: small Python programs that
// use nothing of strapgrav — Python's csv and json modules, and jsonschema
// (Debian python3-jsonschema, deploy/install-deps.sh) — so that a bug shared
// by the writer and a C++ reader cannot hide.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <unistd.h>

namespace strapgrav::test {

/**
 * Reads Geosoft XYZ line data as Geosoft defines it (`/` comment lines, the
 * last one before the data naming the columns, `LINE id` / `TIE id`
 * sections, blank-separated values, `*` the dummy) and compares it with the
 * gravity.csv it came from: the sections are the runs of rows with one line
 * id, in order (TIE for ids starting with T), and every value equals the
 * CSV's within half a unit of the last printed decimal. Prints a JSON
 * summary; exits 1 with the first difference.
 */
inline constexpr const char* kXyzReaderPy = R"PY(
import csv, json, math, sys
xyz_path, csv_path = sys.argv[1], sys.argv[2]
meta, columns, sections, cur, last_comment = {}, None, [], None, None
for n, raw in enumerate(open(xyz_path), 1):
    s = raw.strip()
    if not s:
        continue
    if s.startswith('/'):
        if cur is not None:
            sys.exit(f"{xyz_path}:{n}: comment after the data started")
        body = s[1:].strip()
        if ':' in body:
            k, v = body.split(':', 1)
            meta.setdefault(k.strip(), []).append(v.strip())
        last_comment = body
        continue
    words = s.split()
    if words[0].upper() in ('LINE', 'TIE'):
        if len(words) != 2:
            sys.exit(f"{xyz_path}:{n}: section header is not 'LINE id' / 'TIE id': {s}")
        if columns is None:
            columns = last_comment.split()
        cur = {'kind': words[0].upper(), 'id': words[1], 'rows': []}
        sections.append(cur)
        continue
    if cur is None:
        sys.exit(f"{xyz_path}:{n}: data before the first LINE/TIE header")
    if len(words) != len(columns):
        sys.exit(f"{xyz_path}:{n}: {len(words)} values for {len(columns)} columns")
    cur['rows'].append(words)
rows = list(csv.DictReader(open(csv_path, newline='')))
# the lines of gravity.csv: runs of consecutive rows with one non-empty id
runs, off, prev = [], 0, None
for r in rows:
    if not r['line']:
        off += 1
    elif prev is not None and prev['line'] == r['line']:
        runs[-1][1].append(r)
    else:
        runs.append([r['line'], [r]])
    prev = r
if len(runs) != len(sections):
    sys.exit(f"{len(sections)} sections for {len(runs)} lines in {csv_path}")
worst = 0.0
for sec, (lid, rr) in zip(sections, runs):
    want_kind = 'TIE' if lid.startswith('T') else 'LINE'
    if sec['id'] != lid or sec['kind'] != want_kind:
        sys.exit(f"section {sec['kind']} {sec['id']} where {want_kind} {lid} belongs")
    if len(sec['rows']) != len(rr):
        sys.exit(f"section {lid}: {len(sec['rows'])} rows, gravity.csv has {len(rr)}")
    for got, want in zip(sec['rows'], rr):
        for c, tok in zip(columns, got):
            ref = want[c]
            missing = ref == '' or ref.lower() == 'nan'
            if tok == '*' or missing:
                if not (tok == '*' and missing):
                    sys.exit(f"line {lid} t={want['time_s']} {c}: '{tok}' vs '{ref}' (dummy mismatch)")
                continue
            dec = len(tok.split('.')[1]) if '.' in tok else 0
            d = abs(float(tok) - float(ref))
            if d > 0.5 * 10.0 ** -dec * (1 + 1e-9) + 1e-12 * abs(float(ref)):
                sys.exit(f"line {lid} t={want['time_s']} {c}: {tok} vs {ref}")
            worst = max(worst, d * 10.0 ** dec)
print(json.dumps({'columns': columns, 'sections': [[s['kind'], s['id'], len(s['rows'])] for s in sections],
                  'rows': sum(len(s['rows']) for s in sections), 'off_line_rows': off,
                  'dummies': sum(t == '*' for s in sections for r in s['rows'] for t in r),
                  'worst_in_last_digit': worst, 'meta': meta}))
)PY";

/// Validates a GeoJSON file against a JSON Schema with Python's json and
/// jsonschema; prints "valid N" (features) or "invalid: …" and exits 1.
inline constexpr const char* kGeoJsonValidatorPy = R"PY(
import json, sys, jsonschema
schema = json.load(open(sys.argv[1]))
doc = json.load(open(sys.argv[2]))
jsonschema.Draft7Validator.check_schema(schema)
errors = sorted(jsonschema.Draft7Validator(schema).iter_errors(doc), key=lambda e: list(e.absolute_path))
if errors:
    e = errors[0]
    print("invalid:", e.message[:200], "at", "/".join(str(p) for p in e.absolute_path))
    sys.exit(1)
print("valid", len(doc["features"]))
)PY";

/// The RFC 7946 schema of the tests (tests/data/geojson).
inline std::string geojson_schema_path() {
  return std::string(STRAPGRAV_SOURCE_DIR) + "/tests/data/geojson/feature_collection.schema.json";
}

/// Output (stdout and stderr) of `python3 SCRIPT ARGS`; *status gets pclose's status.
inline std::string run_python(const char* script, const std::string& args, int* status) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("strapgrav-check-" + std::to_string(::getpid()) + "-" +
                                      std::to_string(std::hash<std::string>{}(script)) + ".py");
  std::ofstream(file) << script;
  const std::string cmd = "python3 " + file.string() + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, pipe.get())) > 0) out.append(buf, got);
  *status = pclose(pipe.release());
  std::filesystem::remove(file);
  return out;
}

}  // namespace strapgrav::test
