// Keyboard focus for the views: they take it when the mouse enters, as viewers do.
#pragma once

#include <QAbstractSpinBox>
#include <QApplication>
#include <QLineEdit>
#include <QWidget>

namespace voxsmith {

/// @brief Gives @p view the keyboard focus when the mouse enters it, so that its keys work
/// without a click first; never while the user is typing in a text or number field.
inline void takeFocusOnHover(QWidget *view)
{
    const QWidget *current = view->window()->focusWidget();
    // In a window that is not active this only picks the widget that gets the keys when it
    // is; it never raises or activates the window.
    if (qobject_cast<const QLineEdit *>(current) || qobject_cast<const QAbstractSpinBox *>(current))
        return;
    view->setFocus(Qt::MouseFocusReason);
}

} // namespace voxsmith
