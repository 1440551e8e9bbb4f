#!/usr/bin/perl
# Hardens the message code fastddsgen generates (run by the build after fastddsgen).
#
# fastddsgen 2.x decodes a sequence of strings by resizing the vector to the count read
# from the wire before reading any element, and ignores the sequence's IDL bound. A 100-byte
# sample claiming 2^30 elements made a reader allocate 10 GiB (found by the messages fuzz
# target). Here each element is read before it is added: a count larger than the data
# ends at the data's end (the decoder throws there, HardenedType drops the sample), so what
# a sample can make us allocate is bounded by its size. Fails when any such resize is left,
# so that a changed generator is noticed.
use strict;
use warnings;

my $left = 0;
for my $file (@ARGV) {
  local $/;
  open(my $in, '<', $file) or die "$file: $!";
  my $code = <$in>;
  close($in);
  $code =~ s/(m_\w+)\.resize\(sequence_size\);\n(\s*)for \(auto& item : \1\)\n\s*\{\n(\s*)std::string s;\n\s*dcdr >> s;\n\s*item = s\.c_str\(\);/$1.clear();\n$2for (uint32_t i = 0; i < sequence_size; ++i)\n$2\{\n$3std::string s;\n$3dcdr >> s;\n$3$1.emplace_back(s.c_str());/g;
  if ($code =~ /resize\(sequence_size\)/) {
    print STDERR "$file: a sequence is still resized to a count from the wire\n";
    $left = 1;
  }
  open(my $out, '>', $file) or die "$file: $!";
  print $out $code;
  close($out);
}
exit $left;
