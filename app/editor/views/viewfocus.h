// Keyboard focus for the views: they take it when the mouse enters, as viewers do.
#pragma once

#include <QWidget>

namespace voxsmith {

/// @brief Gives @p view the keyboard focus when the mouse enters it, so that its keys work
/// without a click first, a field typed in before included (the keys come back to the views
/// when the mouse does; Enter and Esc in a field give them back too: MainWindow).
inline void takeFocusOnHover(QWidget *view)
{
    // In a window that is not active this only picks the widget that gets the keys when it
    // is; it never raises or activates the window.
    view->setFocus(Qt::MouseFocusReason);
}

} // namespace voxsmith
