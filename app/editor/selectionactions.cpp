#include "selectionactions.h"

#include "document/document.h"
#include "documentactions.h"
#include "tools/edittool.h"

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QMenu>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QMimeData>
#include <QSpinBox>

namespace voxsmith {

SelectionActions::SelectionActions(QWidget *window, Document *document, EditorState *state, ToolBox *tools, DocumentActions *files)
    : QObject(window), m_window(window), m_document(document), m_state(state), m_tools(tools), m_files(files)
{
}

void SelectionActions::addToEditMenu(QMenu *edit)
{
    auto add = [&](const QString &text, const QKeySequence &key, const QString &name, auto slot) {
        QAction *a = edit->addAction(text, this, slot);
        if (!key.isEmpty())
            a->setShortcut(key);
        a->setObjectName(name);
        return a;
    };
    add(tr("Cu&t"), QKeySequence::Cut, QStringLiteral("CutAction"), &SelectionActions::cut);
    add(tr("&Copy"), QKeySequence::Copy, QStringLiteral("CopyAction"), &SelectionActions::copy);
    add(tr("&Paste"), QKeySequence::Paste, QStringLiteral("PasteAction"), &SelectionActions::paste);
    add(tr("&Delete"), QKeySequence::Delete, QStringLiteral("DeleteAction"), &SelectionActions::deleteSelected)
        ->setToolTip(tr("Delete the selected voxels, or the inspected voxel when nothing is selected"));
    edit->addSeparator();
    add(tr("Select &All"), QKeySequence::SelectAll, QStringLiteral("SelectAllAction"), [this] { m_document->selectAll(); });
    add(tr("Select &None"), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_A), QStringLiteral("SelectNoneAction"), [this] { m_document->selectNone(); });
    add(tr("&Invert Selection"), QKeySequence(Qt::CTRL | Qt::Key_I), QStringLiteral("InvertSelectionAction"), [this] { m_document->invertSelection(); });
    add(tr("Drop &Selection"), QKeySequence(Qt::Key_Escape), QStringLiteral("ClearSelectionAction"), &SelectionActions::escape);
    edit->addSeparator();
    add(tr("&Fill Selection"), QKeySequence(), QStringLiteral("FillSelectionAction"),
        [this] {
            if (const Result<std::size_t> r = m_document->fillSelection(m_state->colour()); !r)
                m_files->showError(tr("Cannot fill"), r.error().message);
        })
        ->setToolTip(tr("Every selected cell becomes a voxel of the current colour"));
    add(tr("Pa&int Selection"), QKeySequence(), QStringLiteral("PaintSelectionAction"), [this] {
        if (!refusedByLayer())
            m_document->paintSelection(m_state->colour());
    })
        ->setToolTip(tr("The selected voxels take the current colour"));
    add(tr("&Hollow Selection"), QKeySequence(), QStringLiteral("HollowSelectionAction"), [this] {
        if (!refusedByLayer())
            m_document->hollowSelection();
    })
        ->setToolTip(tr("Keep a shell one voxel thick of the selected voxels"));
}

void SelectionActions::fillModelMenu(QMenu *model)
{
    QAction *crop = model->addAction(tr("&Crop to Selection"), this, [this] {
        if (const Result<void> r = m_document->cropToSelection(); !r)
            m_files->showError(tr("Cannot crop"), r.error().message);
    });
    crop->setObjectName(QStringLiteral("CropAction"));
    model->addAction(tr("&Resize Canvas..."), this, &SelectionActions::askResizeCanvas)->setObjectName(QStringLiteral("ResizeCanvasAction"));
    model->addSeparator();
    static const char *axes = "XYZ";
    for (int axis = 0; axis < 3; ++axis) {
        const QChar name = QLatin1Char(axes[axis]);
        QAction *a = model->addAction(tr("Turn &%1 90\u00b0").arg(name), this, [this, axis] { turn(axis, 1); });
        a->setObjectName(QStringLiteral("Turn%1Action").arg(name));
        a->setToolTip(tr("Turn the selection, or the whole model, a quarter turn about %1").arg(name));
        QAction *b = model->addAction(tr("Turn %1 -90\u00b0").arg(name), this, [this, axis] { turn(axis, -1); });
        b->setObjectName(QStringLiteral("TurnBack%1Action").arg(name));
    }
    model->addSeparator();
    for (int axis = 0; axis < 3; ++axis) {
        const QChar name = QLatin1Char(axes[axis]);
        QAction *a = model->addAction(tr("&Flip %1").arg(name), this, [this, axis] { flip(axis); });
        a->setObjectName(QStringLiteral("Flip%1Action").arg(name));
        a->setToolTip(tr("Mirror the selection, or the whole model, along %1").arg(name));
    }
}

bool SelectionActions::refusedByLayer()
{
    if (!m_document->isLocked())
        return false;
    Q_EMIT m_files->message(m_document->lockReason(), 6000);
    return true;
}

void SelectionActions::cut()
{
    if (m_document->selectedCells().empty() || refusedByLayer())
        return;
    copy();
    m_document->deleteSelection(tr("Cut"));
}

void SelectionActions::copy()
{
    const QByteArray bytes = m_document->copySelection();
    if (bytes.isEmpty())
        return;
    auto *mime = new QMimeData;
    mime->setData(QString::fromLatin1(Document::ClipboardMime), bytes);
    QApplication::clipboard()->setMimeData(mime);
}

void SelectionActions::paste()
{
    const QMimeData *mime = QApplication::clipboard()->mimeData();
    const QString type = QString::fromLatin1(Document::ClipboardMime);
    if (!mime || !mime->hasFormat(type)) {
        m_files->showError(tr("Nothing to paste"), tr("The clipboard holds no voxels copied from Voxsmith."));
        return;
    }
    if (const Result<std::size_t> r = m_document->paste(mime->data(type)); !r)
        m_files->showError(tr("Cannot paste"), r.error().message);
}

void SelectionActions::deleteSelected()
{
    if (refusedByLayer())
        return;
    if (!m_document->selectedCells().empty())
        m_document->deleteSelection();
    else if (const auto &voxel = m_document->selection())
        m_document->deleteVoxel(*voxel);
}

void SelectionActions::escape()
{
    const ToolPreview p = m_tools->current()->preview();
    if (p.box || p.corner || p.moveOffset) {
        m_tools->cancel(); // a box half made, a drag of the selection
        return;
    }
    if (m_document->dropFloating())
        return; // the paste goes; the selection before it comes back
    if (!m_document->selectedCells().empty())
        m_document->selectNone();
    else
        m_document->select(std::nullopt);
}

void SelectionActions::askResizeCanvas()
{
    if (!m_document->hasGrid())
        return;
    QDialog dialog(m_window);
    dialog.setObjectName(QStringLiteral("ResizeCanvasDialog"));
    dialog.setWindowTitle(tr("Resize Canvas"));
    auto *form = new QFormLayout(&dialog);
    const glm::ivec3 dims = m_document->grid().spec().dims;
    form->addRow(new QLabel(tr("The grid is %1 x %2 x %3 voxels. Add voxels on each side (a negative number takes them away; "
                               "voxels outside the new grid go).").arg(dims.x).arg(dims.y).arg(dims.z), &dialog));
    QSpinBox *boxes[6];
    static const char *axes = "XYZ";
    for (int i = 0; i < 6; ++i) {
        const int axis = i / 2;
        boxes[i] = new QSpinBox(&dialog);
        boxes[i]->setObjectName(QStringLiteral("Resize%1%2").arg(QLatin1Char(axes[axis])).arg(i % 2 ? QStringLiteral("High") : QStringLiteral("Low")));
        boxes[i]->setRange(1 - dims[axis], GridSpec::MaxResolution - dims[axis]);
        form->addRow(i % 2 ? tr("After the last %1:").arg(QLatin1Char(axes[axis])) : tr("Before %1 = 0:").arg(QLatin1Char(axes[axis])), boxes[i]);
    }
    auto *buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted)
        return;
    const glm::ivec3 low(boxes[0]->value(), boxes[2]->value(), boxes[4]->value());
    const glm::ivec3 high(boxes[1]->value(), boxes[3]->value(), boxes[5]->value());
    if (const Result<void> r = m_document->resizeCanvas(low, high); !r)
        m_files->showError(tr("Cannot resize the canvas"), r.error().message);
}

void SelectionActions::turn(int axis, int quarterTurns)
{
    if (const Result<void> r = m_document->turn(axis, quarterTurns); !r)
        m_files->showError(tr("Cannot turn"), r.error().message);
}

void SelectionActions::flip(int axis)
{
    if (const Result<void> r = m_document->flip(axis); !r)
        m_files->showError(tr("Cannot flip"), r.error().message);
}

} // namespace voxsmith
