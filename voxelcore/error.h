// Errors as values: every operation that can fail on user input returns one of these.
#pragma once

#include <QString>
#include <QStringList>

#include <optional>
#include <utility>
#include <variant>

namespace voxsmith {

/// @brief What went wrong, in words meant for the user.
struct Error
{
    enum class Kind {
        Input,     ///< the input file or data is bad (missing, corrupt, no triangles...)
        Output,    ///< the output could not be written (folder, disk, permissions)
        Limit,     ///< a resource limit was hit (GPU limits, memory, resolution)
        Unsupported, ///< the request is valid but this build or machine cannot do it
        Cancelled, ///< the user cancelled
        Internal,  ///< a bug or an unexpected failure
    };
    Kind kind = Kind::Internal;
    QString message;
};

/// @brief A value or an Error. Small on purpose: the project is C++20, so no std::expected.
template<typename T>
class Result
{
public:
    Result(T value) : m_v(std::move(value)) {}
    Result(Error error) : m_v(std::move(error)) {}

    bool ok() const { return m_v.index() == 0; }
    explicit operator bool() const { return ok(); }
    T &value() & { return std::get<0>(m_v); }
    T &&value() && { return std::get<0>(std::move(m_v)); }
    const T &value() const & { return std::get<0>(m_v); }
    const Error &error() const { return std::get<1>(m_v); }
    T *operator->() { return &value(); }
    const T *operator->() const { return &value(); }

private:
    std::variant<T, Error> m_v;
};

/// @brief Success or an Error, for operations that return nothing else.
template<>
class Result<void>
{
public:
    Result() = default;
    Result(Error error) : m_error(std::move(error)) {}

    bool ok() const { return !m_error; }
    explicit operator bool() const { return ok(); }
    const Error &error() const { return *m_error; }

private:
    std::optional<Error> m_error;
};

inline Error makeError(Error::Kind kind, QString message) { return Error{kind, std::move(message)}; }

} // namespace voxsmith
