# Sorts ThreadSanitizer reports (files given as arguments) into ours and the others.
#   awk -v ours=/path/to/source/ -f deploy/tsan-check.awk tsan.*
# Where a stack's access or lock happened is its innermost frame outside the runtime's
# interceptors and the standard library's headers. A report is ours when that frame lies
# in our sources (`ours`, the generated type support excepted) for an access of a data
# race, for the unlock of a mutex misused, for a call in a signal handler; for a
# lock-order inversion when every acquisition of its cycle is ours: Fast DDS takes its
# locks with timed calls TSan does not see, so a cycle through one of its mutexes cannot
# be told from a false one. Where a thread, a mutex or a heap block was made does not
# count (Fast DDS makes its threads in our constructors), except for a thread leak: its
# thread is ours when the first frame above pthread_create and std::thread is. A TSan
# error (a crash, a failed check) counts as ours, so does a report cut off before its
# summary if what it shows is. Ours are printed in full and fail (exit 1); the others are
# counted by their summary line.
function ours_frame(line) { return index(line, ours) > 0 && index(line, "/generated/") == 0 }
function runtime_frame(line) {
  return line ~ /libtsan\.so|\/usr\/include\/|libstdc\+\+\.so|pthread_create|std::thread/
}
function finish(summary) {
  if (inversion) mine = mine || (acquisitions > 0 && ours_acquisitions == acquisitions)
  if (mine) {
    ++n_ours
    printf "tsan: a report from our code (%s):%s\n", file, text
  } else {
    ++n_other
    ++others[summary]
  }
  in_report = 0
}
FNR == 1 && in_report { finish("(cut off before its summary)") }
/^(WARNING|==[0-9]+==ERROR): ThreadSanitizer/ {
  if (in_report) finish("(cut off before its summary)")
  in_report = 1; mine = ($0 ~ /ERROR: ThreadSanitizer/); text = ""; file = FILENAME
  leak = ($0 ~ /thread leak/); inversion = ($0 ~ /lock-order-inversion/)
  acquisitions = 0; ours_acquisitions = 0
  section = "access"; top_seen = 0
}
in_report {
  text = text "\n" $0
  if ($0 ~ /^  [A-Z]/) {
    top_seen = 0
    if ($0 ~ /^  (Location is|Main thread|Mutex M[0-9]+ \(|Mutex M[0-9]+ created|Mutex M[0-9]+ is already|As if synchronized)/)
      section = "context"
    else if ($0 ~ /^  Thread T[0-9]+ /)
      section = leak ? "access" : "context"
    else if (inversion && $0 ~ /^  Mutex M[0-9]+ acquired here/) {
      section = "acquisition"; ++acquisitions
    } else
      section = inversion ? "context" : "access"
  } else if ($0 ~ /^    #[0-9]+ / && !top_seen && section != "context" && !runtime_frame($0)) {
    top_seen = 1
    if (section == "access" && ours_frame($0)) mine = 1
    if (section == "acquisition" && ours_frame($0)) ++ours_acquisitions
  }
}
/^SUMMARY: ThreadSanitizer:/ && in_report {
  summary = $0
  sub(/^SUMMARY: ThreadSanitizer: /, "", summary)
  finish(summary)
}
END {
  if (in_report) finish("(cut off before its summary)")
  printf "tsan: %d reports from our code, %d inside Fast DDS or other uninstrumented code\n", n_ours, n_other
  for (s in others) printf "  %4d x %s\n", others[s], s
  exit n_ours > 0 ? 1 : 0
}
