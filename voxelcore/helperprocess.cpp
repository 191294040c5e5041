#include "helperprocess.h"

#include "moduleloader.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <new>

namespace voxsmith::helperprocess {

namespace {

/// A signal that ended a helper, in words first ("it aborted: signal 6, SIGABRT").
QString signalName(int sig)
{
    const char *name = sigabbrev_np(sig);
    const QString number = name ? QStringLiteral("signal %1, SIG%2").arg(sig).arg(QLatin1String(name)) : QStringLiteral("signal %1").arg(sig);
    QString words;
    switch (sig) {
    case SIGSEGV: words = QStringLiteral("a memory fault"); break;
    case SIGBUS: words = QStringLiteral("a bus error"); break;
    case SIGABRT: words = QStringLiteral("it aborted"); break;
    case SIGFPE: words = QStringLiteral("an arithmetic fault"); break;
    case SIGILL: words = QStringLiteral("an illegal instruction"); break;
    case SIGKILL: words = QStringLiteral("it was killed"); break;
    default: return number;
    }
    return words + QStringLiteral(": ") + number;
}

/// What the helper last said on its standard error; a sanitizer's report by its summary line
/// (its last line only names the process).
QString lastLine(const QByteArray &err)
{
    const QList<QByteArray> lines = err.trimmed().split('\n');
    for (auto it = lines.crbegin(); it != lines.crend(); ++it)
        if (it->startsWith("SUMMARY: "))
            return QString::fromUtf8(it->trimmed()).left(300);
    return lines.isEmpty() ? QString() : QString::fromUtf8(lines.last().trimmed()).left(300);
}

/// What the helper printed on its standard output since the last call: its newest
/// percentage (-1: none) and the input it reported ("input N" lines, added to @p input).
/// A line past 4 KiB is not the helper's: dropped.
int readProgress(QProcess &p, std::uint64_t &input, bool &reading)
{
    int newest = -1;
    while (p.canReadLine()) {
        const QByteArray line = p.readLine(4096).trimmed();
        bool ok = false;
        if (line.startsWith("input ")) {
            if (const qulonglong n = line.mid(6).toULongLong(&ok); ok) {
                input += n;
                reading = true;
            }
            continue;
        }
        const int v = line.toInt(&ok);
        if (ok && v >= 0 && v <= 100)
            newest = v;
    }
    if (p.bytesAvailable() > 4096)
        p.readAll();
    return newest;
}

/// Keeps the last 64 KiB of what the helper writes on its standard error (a library that
/// prints on and on must not fill this process's memory).
void keepTail(QProcess &p, QByteArray &err)
{
    err += p.readAllStandardError();
    constexpr qsizetype Tail = 64 * 1024;
    if (err.size() > 2 * Tail)
        err = err.right(Tail);
}

} // namespace

double timeLimit(const Limits &limits, std::uint64_t inputBytes)
{
    bool ok = false;
    const double base = qEnvironmentVariable("VOXSMITH_IMPORT_TIME_LIMIT").toDouble(&ok);
    const double mib = double(inputBytes) / double(1 << 20);
    return (ok && base > 0.0 ? base : limits.seconds) + limits.secondsPerMiB * std::max(0.0, mib - 1.0);
}

std::uint64_t physicalMemoryBytes()
{
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? std::uint64_t(pages) * std::uint64_t(size) : 0;
}

QString find(const char *fileName)
{
    if (qEnvironmentVariableIsSet("VOXSMITH_IMPORT_IN_PROCESS"))
        return QString();
    return findModuleFile(fileName);
}

Error badAnswer(const Job &job)
{
    return makeError(Error::Kind::Internal, QStringLiteral("cannot read %1: the answer %2 sent back from its helper process does not check out "
                                                           "(a fault in Voxsmith, not necessarily in the file)")
                                                .arg(job.input, job.library));
}

Error outOfMemory(const Job &job)
{
    return makeError(Error::Kind::Limit, QStringLiteral("cannot read %1: %2 ran out of the %3 GiB it may use for this file")
                                             .arg(job.input, job.library).arg(double(job.limits.memoryBytes) / double(1ull << 30), 0, 'f', 1));
}

namespace {

/// A file for the helper's answer that has no name (O_TMPFILE; where the file system has no
/// such files, a name removed at once): however the caller ends, even killed, nothing is left
/// behind. The descriptor closes on exec except in the helper, which opens /dev/fd/N.
int answerFile(const QString &folder)
{
    const QByteArray dir = QFile::encodeName(folder);
    int fd = ::open(dir.constData(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
    if (fd >= 0)
        return fd;
    QByteArray name = dir + "/voxsmith-answer-XXXXXX";
    fd = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd >= 0)
        ::unlink(name.constData());
    return fd;
}

/// Closes a descriptor when it goes out of scope.
struct Descriptor
{
    int fd;
    ~Descriptor()
    {
        if (fd >= 0)
            ::close(fd);
    }
};

} // namespace

Result<void> run(const Job &job, Interrupter &interrupter, const std::function<void(const char *, std::size_t)> &answer)
{
    // The answer goes through shared memory where there is some (/dev/shm is tmpfs).
    const QString folder = QFileInfo(QStringLiteral("/dev/shm")).isWritable() ? QStringLiteral("/dev/shm") : QDir::tempPath();
    const Descriptor answerFd{answerFile(folder)};
    if (answerFd.fd < 0)
        return makeError(Error::Kind::Internal, QStringLiteral("cannot create a file for the helper's answer in %1").arg(folder));
    const int fd = answerFd.fd;

    QProcess p;
    p.setProgram(job.program);
    p.setArguments(QStringList{job.input, QStringLiteral("/dev/fd/%1").arg(fd)} + job.options);
    p.setStandardInputFile(QProcess::nullDevice());
    const rlim_t memory = rlim_t(job.limits.memoryBytes);
    p.setChildProcessModifier([memory, fd] {
        ::fcntl(fd, F_SETFD, 0); // the helper keeps the answer's descriptor across exec
#ifndef VOXSMITH_ASAN
        // An address-space limit; AddressSanitizer's shadow memory needs terabytes of it.
        const rlimit rl{memory, memory};
        setrlimit(RLIMIT_AS, &rl);
#else
        (void)memory;
#endif
        // Ctrl+C in a terminal reaches the whole process group: the caller's interrupter
        // decides, and ends the helper itself. And a helper outlives no caller (its watchdog
        // is the caller), however that ends.
        std::signal(SIGINT, SIG_IGN);
        prctl(PR_SET_PDEATHSIG, SIGKILL);
    });
    // (The loop below asks the interrupter only while the helper runs: a small file can be
    // read before its first question, so a read cancelled already must not start.)
    if (interrupter.wasInterrupted(0))
        return makeError(Error::Kind::Cancelled, QStringLiteral("reading %1 was cancelled").arg(job.input));
    QElapsedTimer clock;
    clock.start();
    p.start();
    if (!p.waitForStarted(30000))
        return makeError(Error::Kind::Internal, QStringLiteral("the helper %1 could not start: %2").arg(job.program, p.errorString()));
    int percent = -1;
    std::uint64_t input = 0; // what it reported reading
    bool reading = false;
    qint64 readingSince = 0;
    QByteArray err;
    while (!p.waitForFinished(50)) {
        const bool wasReading = reading;
        if (const int v = readProgress(p, input, reading); v >= 0)
            percent = v;
        if (reading && !wasReading)
            readingSince = clock.elapsed();
        keepTail(p, err);
        const bool cancelled = interrupter.wasInterrupted(percent);
        const double limit = reading ? timeLimit(job.limits, input) : job.limits.startSeconds;
        if (!cancelled && double(clock.elapsed() - readingSince) / 1000.0 <= limit)
            continue;
        p.kill();
        p.waitForFinished(5000);
        if (cancelled)
            return makeError(Error::Kind::Cancelled, QStringLiteral("reading %1 was cancelled").arg(job.input));
        if (!reading)
            return makeError(Error::Kind::Internal, QStringLiteral("cannot read %1: the helper %2 did not start within %3 s")
                                                        .arg(job.input, job.program).arg(limit, 0, 'f', 0));
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2 was stopped after %3 s without finishing")
                                                 .arg(job.input, job.library, QString::number(limit, 'f', limit == std::floor(limit) ? 0 : 1)));
    }
    keepTail(p, err);
    const QString said = lastLine(err);
    const QString detail = said.isEmpty() ? QString() : QStringLiteral(": ") + said;
    if (p.exitStatus() == QProcess::CrashExit) {
        // QProcess keeps the signal that ended the helper as its exit code.
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2 crashed on it (%3)%4")
                                                 .arg(job.input, job.library, signalName(p.exitCode()), detail));
    }
    if (p.exitCode() == OutOfMemoryExit)
        return outOfMemory(job);
    QFile file;
    if (!file.open(fd, QIODevice::ReadOnly, QFileDevice::DontCloseHandle))
        return makeError(Error::Kind::Internal, QStringLiteral("cannot read the helper's answer for %1").arg(job.input));
    const qint64 size = file.size();
    // A sanitizer's report (its SUMMARY line) ends the helper with a status, not a signal: a crash too.
    if (p.exitCode() != 0 && said.startsWith(QLatin1String("SUMMARY: ")))
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2 crashed on it (a memory fault the sanitizer found: exit status %3)%4")
                                                 .arg(job.input, job.library).arg(p.exitCode()).arg(detail));
    if (p.exitCode() != 0 || size <= 0)
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2 failed on it (exit status %3)%4")
                                                 .arg(job.input, job.library).arg(p.exitCode()).arg(detail));
    // Mapped, not read: a large grid is not copied once more on its way in.
    const uchar *data = file.map(0, size);
    if (!data) {
        const QByteArray bytes = file.readAll();
        if (bytes.size() != size)
            return makeError(Error::Kind::Internal, QStringLiteral("cannot read the helper's answer for %1").arg(job.input));
        answer(bytes.constData(), std::size_t(bytes.size()));
        return {};
    }
    answer(reinterpret_cast<const char *>(data), std::size_t(size));
    return {};
}

int serve(const char *answerPath, const std::function<void(Writer &)> &work)
{
    try {
        QFile out(QFile::decodeName(answerPath));
        Writer w(&out);
        if (!out.open(QIODevice::WriteOnly | QIODevice::Truncate)) {
            std::fprintf(stderr, "cannot write the answer to %s\n", answerPath);
            return 1;
        }
        work(w);
        if (!w.finish() || !out.flush()) {
            std::fprintf(stderr, "cannot write the answer to %s\n", answerPath);
            return 1;
        }
    } catch (const std::bad_alloc &) {
        std::fprintf(stderr, "out of memory\n");
        return OutOfMemoryExit;
    }
    return 0;
}

bool ProgressToCaller::wasInterrupted(int percent)
{
    if (percent < 0 || percent > 100 || m_last.exchange(percent, std::memory_order_relaxed) == percent)
        return false;
    char line[8];
    const int n = std::snprintf(line, sizeof line, "%d\n", percent);
    // One write of a few bytes to a pipe is atomic: threads do not interleave their lines.
    [[maybe_unused]] const ssize_t written = ::write(STDOUT_FILENO, line, std::size_t(n));
    return false;
}

void ProgressToCaller::reading(std::uint64_t bytes)
{
    char line[32];
    const int n = std::snprintf(line, sizeof line, "input %llu\n", static_cast<unsigned long long>(bytes));
    [[maybe_unused]] const ssize_t written = ::write(STDOUT_FILENO, line, std::size_t(n));
}

void Writer::raw(const void *data, std::size_t n)
{
    if (!n)
        return;
    constexpr qsizetype Piece = 1 << 20;
    if (m_device && qsizetype(n) >= Piece) { // a large array goes straight through
        finish();
        m_ok = m_ok && m_device->write(static_cast<const char *>(data), qint64(n)) == qint64(n);
        return;
    }
    m_buffer.append(static_cast<const char *>(data), qsizetype(n));
    if (m_device && m_buffer.size() >= Piece)
        finish();
}

void writeHeader(Writer &w, const char (&magic)[8], const Error *error)
{
    w.raw(magic, sizeof magic);
    w.pod(std::uint8_t(error == nullptr));
    if (error) {
        w.pod(std::int32_t(error->kind));
        w.string(error->message);
    }
}

Result<void> readHeader(Reader &r, const char (&magic)[8], const Error &malformed)
{
    char m[8];
    for (char &c : m)
        c = r.pod<char>();
    if (!r.ok() || std::memcmp(m, magic, sizeof m) != 0)
        return malformed;
    if (r.pod<std::uint8_t>())
        return r.ok() ? Result<void>() : malformed;
    const auto kind = r.pod<std::int32_t>();
    const QString message = r.string();
    if (r.ok() && kind >= 0 && kind <= int(Error::Kind::Internal))
        return makeError(Error::Kind(kind), message);
    return malformed;
}

bool Writer::finish()
{
    if (m_device) {
        m_ok = m_ok && m_device->write(m_buffer) == m_buffer.size();
        m_buffer.clear();
    }
    return m_ok;
}

} // namespace voxsmith::helperprocess
