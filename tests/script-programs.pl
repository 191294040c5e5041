#!/usr/bin/perl
# Every program that the project's scripts and tests call comes from a package that a bare
# Debian 12 has (Essential or Priority: required, and apt) or that ./dev.sh installs (with what
# those depend on). A developer's own machine hides a missing one: /usr/bin/time was called by
# bench/peers.sh, present here, absent on a fresh machine, and peers_script failed there.
#
# It reads each tracked shell script (dev.sh, .ci/run, every *.sh) as bash would split it: the
# first word of each command (after assignments, redirections, `if`, `!`, `exec`, `env`, `sudo`,
# `timeout`, `xvfb-run` and the like), inside $( ), ( ), quotes and `bash -c '...'` included,
# here-documents and comments left out. It also takes the programs the C++ tests start by name
# (QProcess with a literal program). A program the script guards with `command -v NAME` is
# optional there and not checked; a word that is the script's own function, a shell builtin or a
# path into the project is not a program. Each program left must be found on PATH (or at its
# absolute path) and belong to a package in that set.
# Usage: script-programs.pl SOURCE_DIR        (perl-base is Essential: this needs nothing more)
use strict;
use warnings;

my $root = shift @ARGV or die "usage: script-programs.pl SOURCE_DIR\n";
chdir $root or die "cannot enter $root: $!\n";

sub slurp { my ($f) = @_; open(my $h, '<', $f) or die "cannot read $f: $!\n"; local $/; my $t = <$h>; close $h; return $t; }

# --- The packages: dev.sh's lists, and what a bare Debian has.
my $devsh = slurp('dev.sh');
# dev.sh's list of packages NAME: the words between `NAME=(` and `)`, comments left out.
sub listed {
    my ($name) = @_;
    my ($list) = $devsh =~ /^\Q$name\E=\(([^)]*)\)/m or die "no list $name in dev.sh\n";
    $list =~ s/#[^\n]*//g;
    return split ' ', $list;
}
my @wanted = listed('packages');
my @sanitize = listed('sanitize_packages'); # installed by `./dev.sh test --sanitize` only

my (%installed, %depends, %provides);
open(my $q, '-|', 'dpkg-query', '-W', '-f', '${Package}\t${Status}\t${Essential}\t${Priority}\t${Pre-Depends}, ${Depends}\t${Provides}\n')
    or die "dpkg-query: $!\n";
my @base = ('apt');
while (my $line = <$q>) {
    chomp $line;
    my ($pkg, $status, $essential, $priority, $deps, $prov) = split /\t/, $line, -1;
    next unless $status =~ /install ok installed/;
    $installed{$pkg} = 1;
    $depends{$pkg} = $deps;
    push @base, $pkg if $essential eq 'yes' || $priority eq 'required';
    for my $p (split /,\s*/, $prov // '') {
        $p =~ s/\s*\(.*//;
        push @{$provides{$p}}, $pkg if $p ne '';
    }
}
close $q;
my @missing = grep { !$installed{$_} } @wanted;
die "dev.sh's packages are not all installed here (./dev.sh installs them): @missing\n" if @missing;
push @wanted, grep { $installed{$_} } @sanitize;

# The closure over Pre-Depends and Depends: of alternatives, the first that is installed (what
# apt would pick on a bare machine, which has none of them), a virtual package by its provider.
my %closure;
my @todo = (@wanted, @base);
while (defined(my $pkg = shift @todo)) {
    $pkg =~ s/:.*//;
    next if $closure{$pkg}++;
    for my $dep (split /,\s*/, $depends{$pkg} // '') {
        for my $alt (split /\s*\|\s*/, $dep) {
            (my $name = $alt) =~ s/[\s(:].*//;
            next if $name eq '';
            if ($installed{$name}) { push @todo, $name; last; }
            if ($provides{$name}) { push @todo, $provides{$name}[0]; last; }
        }
    }
}

# --- Reading a script as bash splits it.
my %builtin = map { $_ => 1 } split ' ', `bash -c 'compgen -b; compgen -k'`;
my %keyword = map { $_ => 1 } qw(if then else elif fi do done while until ! { } time esac);
my %opener = map { $_ => 1 } qw(for case select function);

# Parses TEXT from position POS in MODE ('cmd', 'paren', 'subst', 'array', 'dq', 'sq', 'brace',
# 'arith'); appends each command's words to @$cmds and returns the position after the end.
# A word is [text, literal?]; literal is false when any part of it was quoted or expanded.
sub parse {
    my ($text, $pos, $mode, $cmds) = @_;
    my $commands = ($mode eq 'cmd' || $mode eq 'paren' || $mode eq 'subst');
    my @seg;
    my ($word, $lit, $sq, $started) = ('', 1, undef, 0);
    my ($redirect, @heredocs) = (0);
    my $line_start = @$cmds;
    my $end_word = sub {
        if ($started) {
            if ($redirect) { $redirect = 0; }
            else { push @seg, [$word, $lit, $sq]; }
        }
        ($word, $lit, $sq, $started) = ('', 1, undef, 0);
    };
    my $end_seg = sub {
        $end_word->();
        push @$cmds, [@seg] if @seg && $commands;
        @seg = ();
    };
    my $n = length $text;
    while ($pos < $n) {
        my $c = substr($text, $pos, 1);
        my $two = substr($text, $pos, 2);
        if ($mode eq 'sq') { return $pos + 1 if $c eq "'"; $pos++; next; }
        if ($c eq '\\') {
            if (substr($text, $pos + 1, 1) eq "\n") { $pos += 2; next; }
            $word .= substr($text, $pos + 1, 1); $started = 1; $pos += 2; next;
        }
        if ($mode eq 'dq' && $c eq '"') { return $pos + 1; }
        if ($mode eq 'brace' && $c eq '}') { return $pos + 1; }
        if ($mode eq 'arith' && $two eq '))') { return $pos + 2; }
        if (substr($text, $pos, 3) eq '$((') { my $s = $pos; $pos = parse($text, $pos + 3, 'arith', $cmds); $word .= substr($text, $s, $pos - $s); $lit = 0; $started = 1; next; }
        if ($two eq '$(') { my $s = $pos; $pos = parse($text, $pos + 2, 'subst', $cmds); $word .= substr($text, $s, $pos - $s); $lit = 0; $started = 1; next; }
        if ($two eq '${') { my $s = $pos; $pos = parse($text, $pos + 2, 'brace', $cmds); $word .= substr($text, $s, $pos - $s); $lit = 0; $started = 1; next; }
        if ($c eq '`') { my $e = index($text, '`', $pos + 1); $e = $n if $e < 0;
            parse(substr($text, $pos + 1, $e - $pos - 1), 0, 'cmd', $cmds); $pos = $e + 1; $lit = 0; $started = 1; next; }
        if ($c eq '$') { $lit = 0; $word .= $c; $started = 1; $pos++; next; }
        if ($c eq '"') { my $s = $pos; $pos = parse($text, $pos + 1, 'dq', $cmds); $word .= substr($text, $s, $pos - $s); $lit = 0; $started = 1; next; }
        if ($mode eq 'dq' || $mode eq 'brace' || $mode eq 'arith') {
            if ($c eq "'" && $mode eq 'brace') { my $e = index($text, "'", $pos + 1); $pos = $e < 0 ? $n : $e + 1; next; }
            $pos++; next;
        }
        # Command and array text.
        if ($c eq "'") {
            my $e = index($text, "'", $pos + 1); $e = $n if $e < 0;
            $sq = substr($text, $pos + 1, $e - $pos - 1); $lit = 0; $started = 1; $pos = $e + 1; next;
        }
        if ($c eq '#' && !$started) { my $e = index($text, "\n", $pos); $pos = $e < 0 ? $n : $e; next; }
        if ($c eq "\n") {
            $end_seg->() if $mode ne 'array';
            $end_word->() if $mode eq 'array';
            $pos++;
            for my $h (@heredocs) { # skip each here-document's body, to its delimiter line
                my $re = $h->[1] ? qr/^\t*\Q$h->[0]\E$/m : qr/^\Q$h->[0]\E$/m;
                pos($text) = $pos;
                $pos = $text =~ /$re/g ? pos($text) : $n;
            }
            @heredocs = ();
            $line_start = @$cmds;
            next;
        }
        if ($c eq ' ' || $c eq "\t") { $end_word->(); $pos++; next; }
        if ($c eq '<' || $c eq '>' || ($c eq '&' && substr($text, $pos + 1, 1) eq '>')) {
            $word = '' if $word =~ /^\d+$/ && $lit; # the descriptor of 2>
            $started = 0 if $word eq '';
            $end_word->();
            if (substr($text, $pos, 3) eq '<<<') { $pos += 3; $redirect = 1; next; }
            if ($two eq '<<') {
                $pos += 2;
                my $strip = substr($text, $pos, 1) eq '-';
                $pos++ if $strip;
                $pos++ while substr($text, $pos, 1) =~ /[ \t]/;
                substr($text, $pos) =~ /^['"]?([A-Za-z_0-9]+)['"]?/;
                push @heredocs, [$1, $strip] if defined $1;
                $pos += length $&;
                next;
            }
            $pos++ while substr($text, $pos, 1) =~ /[<>&]/;
            my $dup = substr($text, $pos - 1, 1) eq "&" && substr($text, $pos, 1) =~ /[0-9-]/;
            $pos++ while $dup && substr($text, $pos, 1) =~ /[0-9-]/;
            $redirect = !$dup; # 2>&1 names its target already
            next;
        }
        if ($mode eq 'array') { if ($c eq ')') { $end_word->(); return $pos + 1; } $word .= $c; $started = 1; $pos++; next; }
        if ($c eq '(') {
            if ($started && $word =~ /^[A-Za-z_][A-Za-z_0-9]*\+?=$/) { $pos = parse($text, $pos + 1, 'array', $cmds); $end_word->(); next; }
            $end_seg->();
            $pos = parse($text, $pos + 1, 'paren', $cmds); next;
        }
        if ($c eq ')') {
            if ($mode eq 'paren' || $mode eq 'subst') { $end_seg->(); return $pos + 1; }
            # A case pattern (eight|*.nine): the words since the line began were no command.
            splice(@$cmds, $line_start); @seg = (); ($word, $lit, $sq, $started) = ('', 1, undef, 0); $pos++; next;
        }
        if ($c eq ';' || $c eq '|' || $c eq '&') {
            $end_seg->();
            $line_start = @$cmds if $two eq ';;';
            $pos += $two eq ';;' ? 2 : 1;
            next;
        }
        $word .= $c; $started = 1; $pos++;
    }
    $end_seg->();
    return $pos;
}

# The programs that TEXT calls. A function of the script is a wrapper (WRAPPERS) when it runs
# its arguments as a command ("$@"), as dev.sh's with_display does; WRAPS is set when TEXT does.
sub programs_of {
    my ($text, $functions, $guarded, $wrappers, $wraps) = @_;
    $wrappers //= {};
    my $ignored;
    $wraps //= \$ignored;
    my @cmds;
    parse($text, 0, 'cmd', \@cmds);
    my @found;
    for my $seg (@cmds) {
        my @w = @$seg;
        while (@w) {
            my ($t, $l, $sq) = @{$w[0]};
            if ($t =~ /^[A-Za-z_][A-Za-z_0-9]*\+?=/) { shift @w; next; }
            if ($t eq '"$@"') { $$wraps = 1; last; }
            if ($l && $wrappers->{$t}) { shift @w; next; } # with_display ctest ...: ctest
            if ($l && $keyword{$t}) { shift @w; next; }
            last if $l && $opener{$t};
            if ($l && ($t eq 'exec' || $t eq 'nohup' || $t eq 'sudo' || $t eq 'nice')) { shift @w; next; }
            if ($l && $t eq 'command') { shift @w; last if @w && $w[0][0] =~ /^-[vV]$/; next; }
            if ($l && ($t eq 'env' || $t eq 'setsid' || $t eq 'timeout' || $t eq 'xvfb-run')) {
                push @found, $t; shift @w;
                while (@w && ($w[0][0] =~ /^-/ || ($w[0][1] && $w[0][0] =~ /^[A-Za-z_][A-Za-z_0-9]*=/) ||
                              ($t eq 'timeout' && $w[0][0] =~ /^[0-9.]+[smhd]?$/))) {
                    my $opt = shift(@w)->[0];
                    shift @w if @w && (($t eq 'env' && $opt eq '-u') || ($t eq 'xvfb-run' && $opt =~ /^-[sneflw]$/) ||
                                       ($t eq 'timeout' && $opt =~ /^-[sk]$/));
                }
                next;
            }
            if (($t eq 'bash' || $t eq 'sh') && $l) { # bash -c '...': its text is commands too
                for my $i (1 .. $#w - 1) {
                    push @found, programs_of($w[$i + 1][2], $functions, $guarded, $wrappers, $wraps) if $w[$i][0] eq '-c' && defined $w[$i + 1][2];
                }
            }
            last unless $l;
            last if $t =~ m{^\.{0,2}/?[^/]*/} && $t !~ m{^/}; # a path into the project
            last if $t =~ /[*?\[\]=]/ || $t =~ /^-/ || $t =~ /^[0-9.]*$/;
            last if $builtin{$t} || $functions->{$t} || $guarded->{$t};
            push @found, $t;
            last;
        }
    }
    return @found;
}

# The reader itself, on the shapes the scripts use: what it must find, and nothing else.
{
    my $sample = <<'SAMPLE';
wrap() { xvfb-run -a -s "-screen 0 8x8x24" "$@"; }
out=$(LANG=C one -x "$(two "$a")" 2>&1 | three) # four
[ -x "$b" ] && ! five <<<"$out" >/dev/null
if ENV=1 timeout 5 six; then wrap seven; fi
case $x in
    eight|*.nine) exec env -u DISPLAY ten --flag ;;
esac
cat <<EOF
eleven twelve
EOF
jobs=${JOBS:-$(( ($(thirteen) + 1) / 2 ))}
args=(fourteen fifteen) && bash -c 'sixteen; seventeen "$0"' x
for w in eighteen; do command -v nineteen >/dev/null || echo twenty; done
SAMPLE
    my %f = (wrap => 1);
    my $wraps = 0;
    programs_of("xvfb-run -a \"\$@\"", {}, {}, {}, \$wraps);
    my $got = join ' ', sort(programs_of($sample, \%f, {}, {wrap => 1}));
    my $want = join ' ', sort(qw(xvfb-run one two three five timeout six seven env ten cat thirteen bash sixteen seventeen));
    die "the script reader is broken: found '$got', expected '$want'\n" unless $got eq $want && $wraps;
}

my @scripts = grep { $_ eq 'dev.sh' || $_ eq '.ci/run' || /\.sh$/ } split /\n/, `git ls-files`;
die "no scripts found (is $root a git checkout?)\n" unless @scripts;
my %uses; # program => [scripts]
for my $s (@scripts) {
    my $text = slurp($s);
    my %functions = map { $_ => 1 } $text =~ /^\s*(?:function\s+)?([A-Za-z_][A-Za-z_0-9-]*)\s*\(\)/mg;
    my %guarded = map { $_ => 1 } $text =~ /command -v "?([A-Za-z_][A-Za-z_0-9.+-]*)/g;
    my %seen;
    my %wrappers;
    while ($text =~ /^\s*(?:function\s+)?([A-Za-z_][A-Za-z_0-9-]*)\s*\(\)\s*\{(.*?)(?:^\}|\}\s*$)/msg) {
        my ($name, $body, $wraps) = ($1, $2, 0);
        programs_of($body, \%functions, \%guarded, {}, \$wraps);
        $wrappers{$name} = 1 if $wraps;
    }
    push @{$uses{$_}}, $s for grep { !$seen{$_}++ } programs_of($text, \%functions, \%guarded, \%wrappers);
}
# The C++ tests' QProcess programs named by a literal (not a path into the build).
for my $f (grep { m{^tests/.*\.cpp$} } split /\n/, `git ls-files`) {
    my $text = slurp($f);
    my %seen;
    my @programs = $text =~ /(?:\.start|execute|runTool)\(QStringLiteral\("([^"]+)"\)/g;
    # const QStringList goxel{QStringLiteral("goxel"), ...}; ... runTool(goxel[0], ...)
    while ($text =~ /QStringList (\w+)\{QStringLiteral\("([^"]+)"\)/g) {
        my ($list, $program) = ($1, $2);
        push @programs, $program if $text =~ /(?:\.start|runTool)\(\Q$list\E\[0\]/;
    }
    for my $p (@programs) {
        push @{$uses{$p}}, $f unless $seen{$p}++;
    }
}

sub owner {
    my ($path) = @_;
    my @tries = ($path);
    (my $real = $path) =~ s{^/usr(/s?bin/)}{$1};
    push @tries, $real, "/usr$path";
    my $r = readlink($path);
    push @tries, $r =~ m{^/} ? $r : ($path =~ s{[^/]+$}{}r) . $r if defined $r;
    for my $t (@tries) {
        my $out = `dpkg-query -S '$t' 2>/dev/null`;
        return $1 if $out =~ /^([^:,\s]+)[:,]/m;
    }
    # An alternative (/usr/bin/awk -> /etc/alternatives/awk -> mawk): follow it to its file.
    chomp(my $target = `readlink -f '$path'`);
    return $target ne $path ? owner($target) : undef;
}

my @path = split /:/, $ENV{PATH} // '/usr/bin:/bin';
my $failures = 0;
my $count = 0;
for my $p (sort keys %uses) {
    $count++;
    my $where = join(', ', @{$uses{$p}});
    my $file = $p =~ m{^/} ? (-x $p ? $p : undef) : (grep { -x "$_/$p" && !-d "$_/$p" } @path)[0];
    $file = "$file/$p" if defined $file && $p !~ m{^/};
    unless (defined $file) { print "FAIL: $p (called by $where) is not installed here: no package provides it\n"; $failures++; next; }
    my $pkg = owner($file);
    unless (defined $pkg) { print "FAIL: $p (called by $where) is $file, which no Debian package installed\n"; $failures++; next; }
    $pkg =~ s/:.*//;
    if ($closure{$pkg}) { print "ok: $p ($pkg)\n"; next; }
    print "FAIL: $p (called by $where) comes from $pkg, which a bare Debian 12 lacks and dev.sh does not install\n";
    $failures++;
}
print "$count programs called by ", scalar(@scripts), " scripts and the tests\n";
die "no program found in the scripts: the reader is broken\n" if $count < 20;
exit($failures ? 1 : 0);
