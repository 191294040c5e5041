// Running third-party parsers in a helper process: a file that crashes, hangs or exhausts the
// library (assimp for meshes, OpenVDB for .vdb files) costs that process, not the program and
// the user's work. The helper writes its answer to a file in shared memory (/dev/shm), which
// the caller maps and decodes with every length checked; progress comes back on its standard
// output. The helpers: voxsmith-import-helper (mesh/importhelper.h) and voxsmith-vdb-helper
// (formats/vdbhelper.h). See INTERNALS.md, "Helper processes".
#pragma once

#include "error.h"
#include "interrupter.h"

#include <QByteArray>
#include <QIODevice>
#include <QString>
#include <QStringList>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <type_traits>
#include <vector>

namespace voxsmith::helperprocess {

/// @brief The limits a helper runs under: address space (bytes) and wall-clock time. Time is
/// in proportion to the input: up to startSeconds for the helper to start (its libraries load),
/// then, from the first input it reports (Interrupter::reading()), timeLimit() of all it has
/// reported, which grows as it opens more files (a glTF's buffers, textures).
struct Limits
{
    std::uint64_t memoryBytes = 0;
    double startSeconds = 30.0;
    double seconds = 2.0;       ///< for an input up to 1 MiB; $VOXSMITH_IMPORT_TIME_LIMIT overrides it
    double secondsPerMiB = 2.0; ///< for each MiB past the first
};

/// @brief The time @p limits give an input of @p inputBytes: seconds (or what
/// $VOXSMITH_IMPORT_TIME_LIMIT says) plus secondsPerMiB for each MiB past the first.
double timeLimit(const Limits &limits, std::uint64_t inputBytes);

/// @brief The machine's physical memory in bytes (0 where unknown).
std::uint64_t physicalMemoryBytes();

/// @brief The helper program @p fileName in the module folders (moduleloader.h), or empty when
/// it is not there or $VOXSMITH_IMPORT_IN_PROCESS is set (then the library runs in-process).
QString find(const char *fileName);

/// @brief One run of a helper: `PROGRAM INPUT ANSWER OPTIONS...`.
struct Job
{
    QString program;
    QString input;       ///< the file it reads; also named in every error
    QStringList options; ///< after the answer's file name
    Limits limits;
    QString library;     ///< who does the reading, for errors: "the importer (assimp)", "OpenVDB"
};

/// @brief What an answer that does not decode says: the file, and whose fault it is.
Error badAnswer(const Job &job);

/// @brief What a helper's failure says when its memory ran out.
Error outOfMemory(const Job &job);

/// @brief Runs @p job, forwarding its progress to @p interrupter and ending it when that
/// cancels or the time limit passes. When the helper exits 0 with an answer, calls
/// @p answer with the answer's bytes (mapped; valid during the call) and returns success.
/// Otherwise an error that says how the helper failed: a signal, the time limit, its memory
/// (exit status 3, the helper's std::bad_alloc), or another exit status with the last line of
/// its standard error.
Result<void> run(const Job &job, Interrupter &interrupter, const std::function<void(const char *data, std::size_t size)> &answer);

/// @brief The helper's side: main()'s exit status for running out of memory.
inline constexpr int OutOfMemoryExit = 3;

class Writer;
/// @brief The helper's side: runs @p work, which reads the input and encodes what it found
/// into the Writer, onto the answer file @p answerPath. Returns main()'s exit status: 0, 1
/// when the answer cannot be written, OutOfMemoryExit for std::bad_alloc.
int serve(const char *answerPath, const std::function<void(Writer &answer)> &work);

/// @brief The helper's side: an interrupter that reports progress on standard output, where
/// run() reads it (one line per change of percentage). It never interrupts: the caller cancels
/// by ending the helper.
class ProgressToCaller final : public Interrupter
{
public:
    bool wasInterrupted(int percent) override;
    /// @brief Tells the caller ("input N"), whose watchdog gives the helper time for it.
    void reading(std::uint64_t bytes) override;

private:
    std::atomic<int> m_last{-1};
};

/// @brief Writes the answer: plain values, arrays and strings, to a device in 1 MiB pieces
/// (the helper writes straight into the answer file) or to memory.
class Writer
{
public:
    /// @brief Writes to @p device; null: to memory (take()).
    explicit Writer(QIODevice *device = nullptr) : m_device(device) {}
    template<typename T>
    void pod(const T &v)
    {
        static_assert(std::is_trivially_copyable_v<T>);
        raw(&v, sizeof v);
    }
    template<typename T>
    void array(const std::vector<T> &v)
    {
        static_assert(std::is_trivially_copyable_v<T>);
        pod(std::uint64_t(v.size()));
        if (!v.empty())
            raw(v.data(), v.size() * sizeof(T));
    }
    void string(const QString &s) { bytes(s.toUtf8()); }
    void bytes(const QByteArray &b)
    {
        pod(std::uint64_t(b.size()));
        raw(b.constData(), std::size_t(b.size()));
    }
    void raw(const void *data, std::size_t n);
    /// @brief Writes what is buffered; false when the device failed on any write.
    bool finish();
    QByteArray take() { return std::move(m_buffer); }

private:
    QIODevice *m_device;
    QByteArray m_buffer;
    bool m_ok = true;
};

/// @brief Reads what a Writer wrote. Every read is checked against what is left, so a
/// malformed answer is an error (ok() false), not a crash or an allocation without bound.
class Reader
{
public:
    Reader(const char *data, std::size_t size) : m_p(data), m_left(size) {}
    bool ok() const { return m_ok; }
    bool atEnd() const { return m_left == 0; }
    void fail() { m_ok = false; }
    template<typename T>
    T pod()
    {
        static_assert(std::is_trivially_copyable_v<T>);
        T v{};
        if (take(sizeof v))
            std::memcpy(&v, m_p - sizeof v, sizeof v);
        return v;
    }
    template<typename T>
    std::vector<T> array()
    {
        const auto n = pod<std::uint64_t>();
        if (!m_ok || n > m_left / sizeof(T)) {
            m_ok = false;
            return {};
        }
        std::vector<T> v(n);
        if (n) // memcpy from or to null is undefined even for no bytes
            std::memcpy(v.data(), m_p, n * sizeof(T));
        take(n * sizeof(T));
        return v;
    }
    QString string()
    {
        const auto n = pod<std::uint64_t>();
        if (!m_ok || n > m_left) {
            m_ok = false;
            return {};
        }
        const QString s = QString::fromUtf8(m_p, qsizetype(n));
        take(n);
        return s;
    }
    /// @brief A count of items that take at least @p minItemBytes each: more than what is left
    /// could hold fails (so a hostile count cannot make the caller reserve for it).
    std::uint64_t count(std::size_t minItemBytes)
    {
        const auto n = pod<std::uint64_t>();
        if (m_ok && n > m_left / std::max<std::size_t>(1, minItemBytes))
            m_ok = false;
        return m_ok ? n : 0;
    }

private:
    bool take(std::size_t n)
    {
        if (!m_ok || n > m_left) {
            m_ok = false;
            return false;
        }
        m_p += n;
        m_left -= n;
        return true;
    }
    const char *m_p;
    std::size_t m_left;
    bool m_ok = true;
};

/// @brief The start of every answer: the helper's 8-byte @p magic, then whether a value follows
/// or, when @p error is not null, that error (its kind and message).
void writeHeader(Writer &w, const char (&magic)[8], const Error *error);

/// @brief Reads what writeHeader() wrote: success when a value follows; otherwise the helper's
/// error, or @p malformed when the header is (a wrong magic, a cut, an unknown kind).
Result<void> readHeader(Reader &r, const char (&magic)[8], const Error &malformed);

} // namespace voxsmith::helperprocess
